// A cut part as a textured glTF 2.0 binary (.glb): its mesh in the part's frame (metres, +Y up as
// modelled), UVs of its atlas, the base colour baked from the field and the fibre direction for
// anisotropic shading (KHR_materials_anisotropy).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "xylo/texture/surface_texture.h"

namespace xylo {

/// The roughness hint of a texel: 0.55 for closed wood, up to 0.9 where vessels open at the
/// surface (pores scatter; a planed surface between them is smoother).
inline double roughnessOf(double vesselOccupancy) { return 0.55 + 0.35 * vesselOccupancy; }

struct GlbFiles {
    size_t vertices = 0, triangles = 0;
    uint64_t bytes = 0;
};

/// Writes `path` whole or not at all. `mesh`: renderMesh() of the part and its atlas (split where
/// charts meet; TANGENT along +u with w such that B = +v, surface_texture.h).
/// Material: metallic 0, roughness roughnessOf(vessel occupancy) as metallicRoughnessTexture,
/// baseColorTexture the sRGB colour, and
/// KHR_materials_anisotropy with anisotropyTexture (R, G: the fibre's tangent-space direction
/// mapped from [−1, 1] to [0, 1]; B: its strength) and anisotropyStrength 1. Positions are
/// mm × 0.001 (glTF is metres). RuntimeError if tinygltf cannot write.
/// `colourPng`: colourPng(textures) when already made (the .obj's colour image is the same bytes).
GlbFiles writeGlb(const std::string& path, const std::string& name, const RenderMesh& mesh,
                  const SurfaceTextures& textures, const std::vector<uint8_t>* colourPng = nullptr);

/// The base colour of `textures` as PNG bytes: sRGB, 8 bits (the .glb's baseColorTexture, the
/// .obj's map_Kd).
std::vector<uint8_t> colourPng(const SurfaceTextures& textures);

}  // namespace xylo
