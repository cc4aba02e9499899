// A cut part as a textured Wavefront OBJ (with its MTL and PNGs), and its baked maps as one
// OpenEXR file of named channels for users who shade the wood themselves.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "xylo/texture/surface_texture.h"

namespace xylo {

struct ObjFiles {
    std::string obj, mtl, colourPng, roughnessPng;  ///< file names, in the folder of `objPath`
    size_t vertices = 0, triangles = 0;
};

/// Writes STEM.obj, STEM.mtl, STEM.png (the base colour, sRGB) and STEM-roughness.png (grey,
/// roughnessOf(vessel occupancy)) beside `objPath` (which ends in .obj), each whole or not at all.
/// The OBJ: `mesh`'s vertices (renderMesh() of the part and its atlas) (v, vt, vn; vt's v turned up, OBJ's convention), in the
/// mesh file's units as modelled (mm ÷ mmPerUnit; a comment says which), one material. The MTL:
/// Kd 1 1 1 with map_Kd, and the PBR extension's Pr/Pm/map_Pr (Blender's and others' readers).
/// RuntimeError on I/O.
/// `colourPng`: colourPng(textures) when already made (gltf_out.h), else made here.
ObjFiles writeObj(const std::string& objPath, const std::string& name, const RenderMesh& mesh, double mmPerUnit,
                  const SurfaceTextures& textures, const std::vector<uint8_t>* colourPng = nullptr);

/// Writes every plane of the baked textures (surface_texture.h: color.RGB linear, fiber.XYZ in the
/// part frame, anisotropy.U/V/strength, vessel.V, ray.V, dive.V in radians, inside.V) to `path`
/// as OpenEXR, 16-bit half floats (the maps' data to 3 or 4 digits: colour and fibre components to
/// 0.05 %, the dive angle to 0.001 rad; half the disk of 32-bit), with the atlas's layout in the
/// header (xylo:texelsPerMm, xylo:part, xylo:uvs "own" or "xylo atlas"). Atomic.
void writeTextureMaps(const std::string& path, const std::string& name, const UvAtlas& atlas,
                      const SurfaceTextures& textures);

}  // namespace xylo
