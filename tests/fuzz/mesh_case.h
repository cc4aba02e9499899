// One input of fuzz_mesh, shared by the fuzz target and the regression test that replays its
// seed corpus (tests/test_mesh_intake.cpp): the first byte's low bits pick the format (OBJ, PLY,
// OFF, STL, glTF, GLB), bit 3 asks for --repair, the rest is the file. Such a file gives closed
// parts of positive, finite volume or is refused with an InputError, never anything else.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "xylo/core/error.h"
#include "xylo/mesh/mesh_intake.h"

namespace xylo::fuzz {

/// Runs one input; "" when it held, else what broke. Throws what the intake throws but InputError.
inline std::string runMeshCase(const uint8_t* data, size_t size) {
    if (size == 0) return "";
    static const char* const extensions[] = {".obj", ".ply", ".off", ".stl", ".gltf", ".glb", ".obj", ".stl"};
    const std::string path = (std::filesystem::temp_directory_path() /
                              ("xylo-fuzz-mesh-" + std::to_string(getpid()) + extensions[data[0] & 7]))
                                 .string();
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return "";
    std::fwrite(data + 1, 1, size - 1, f);
    std::fclose(f);
    std::string broken;
    try {
        MeshIntakeOptions options;
        options.repair = data[0] & 8;
        // A coarse level-set rebuild: the same code at an eighth of the resolution (a 10-mm cube
        // rebuilt at 64 voxels across gives some 50 000 triangles: seconds an input under ASan),
        // at most 20 000 voxels over its surface.
        options.rebuildVoxelsAcrossThinnest = 8;
        options.rebuildMaxSurfaceVoxels = 2e4;
        const MeshIntake intake = readMeshParts(path, options);
        for (const MeshPart& part : intake.parts)
            if (!(part.volumeMm3 > 0) || !std::isfinite(part.volumeMm3) || part.mesh.triangles.empty())
                broken = "part " + part.name + " cannot be cut (volume " + std::to_string(part.volumeMm3) + " mm³, " +
                         std::to_string(part.mesh.triangles.size()) + " triangles) but got through";
    } catch (const InputError&) {
    }
    std::remove(path.c_str());
    return broken;
}

}  // namespace xylo::fuzz
