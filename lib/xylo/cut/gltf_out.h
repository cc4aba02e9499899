// A cut part as a textured glTF 2.0 binary (.glb): its mesh in the part's frame (metres, +Y up as
// modelled), UVs of its atlas, the base colour baked from the field and the fibre direction for
// anisotropic shading (KHR_materials_anisotropy).
#pragma once

#include <cstdint>
#include <string>

#include "xylo/cut/surface_texture.h"

namespace xylo {

struct GlbFiles {
    size_t vertices = 0, triangles = 0;
    uint64_t bytes = 0;
};

/// Writes `path` whole or not at all. Vertices are split where charts meet (a point keeps one
/// vertex per chart it belongs to); normals are the area-weighted normals of the chart's
/// triangles at the point; TANGENT is the chart's +u with w = −1 (surface_texture.h: B = +v).
/// Material: metallic 0, roughness 0.55, baseColorTexture the sRGB colour, and
/// KHR_materials_anisotropy with anisotropyTexture (R, G: the fibre's tangent-space direction
/// mapped from [−1, 1] to [0, 1]; B: its strength) and anisotropyStrength 1. Positions are
/// mm × 0.001 (glTF is metres). RuntimeError if tinygltf cannot write.
GlbFiles writeGlb(const std::string& path, const std::string& name, const TriangleMesh& mesh, const UvAtlas& atlas,
                  const SurfaceTextures& textures);

}  // namespace xylo
