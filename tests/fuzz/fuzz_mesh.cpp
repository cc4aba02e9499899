// libFuzzer target: the mesh readers and the cleaner of `xylo cut` (readMeshParts: read, clean,
// check, and in bit 3 of the first byte, repair). The first byte's low bits pick the format
// (OBJ, PLY, OFF, STL, glTF, GLB); the rest is the file. A file gives closed parts of positive,
// finite volume or is refused with an InputError, never anything else.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "xylo/core/error.h"
#include "xylo/cut/mesh_intake.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size == 0) return 0;
    static const char* const extensions[] = {".obj", ".ply", ".off", ".stl", ".gltf", ".glb", ".obj", ".stl"};
    static const std::string base = (std::filesystem::temp_directory_path() / ("xylo-fuzz-mesh-" + std::to_string(getpid()))).string();
    const std::string path = base + extensions[data[0] & 7];
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data + 1, 1, size - 1, f);
    std::fclose(f);
    using namespace xylo;
    try {
        MeshIntakeOptions options;
        options.repair = data[0] & 8;
        const MeshIntake intake = readMeshParts(path, options);
        for (const MeshPart& part : intake.parts)
            if (!(part.volumeMm3 > 0) || !std::isfinite(part.volumeMm3) || part.mesh.triangles.empty())
                std::abort();  // a part that cannot be cut got through
    } catch (const InputError&) {
    }
    std::remove(path.c_str());
    return 0;
}
