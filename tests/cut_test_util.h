// Helpers shared by the tests of cut parts: their logs, a part from a mesh made in the test, and a command's
// output (the tests that run meshio, CalculiX or the glTF validator).
#pragma once

#include <cstdio>
#include <string>
#include <utility>

#include "xylo/mesh/mesh.h"

namespace xylo::test {

/// The cut tests' log: 600 mm long, 120 mm in radius (40 rings of 3 mm), straight grain.
inline const std::string kCutLog = R"(xylo = 1
[log]
length_mm = 600
[rings]
years = 40
width_mm = 3
)";
/// The texture tests' log: kCutLog with spiral grain and diffuse vessels, so that colour, fibre
/// and vessels all vary over a face.
inline const std::string kTexturedLog = kCutLog + R"([grain]
spiral = 0.05
[vessels]
kind = "diffuse"
density_per_mm2 = 10
radius_mm = 0.05
)";

/// A part of the given name from a closed, outward mesh the test made (no intake), its volume
/// the mesh's.
inline MeshPart partOf(const std::string& name, TriangleMesh mesh) {
    MeshPart p;
    p.name = name;
    p.mesh = std::move(mesh);
    p.volumeMm3 = signedVolume(p.mesh);
    return p;
}

/// A shell command's exit status (as pclose gives it; -1 if it could not start) and its standard output.
inline std::pair<int, std::string> runCommand(const std::string& command) {
    std::string out;
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return {-1, out};
    char buf[4096];
    for (size_t n; (n = fread(buf, 1, sizeof buf, pipe)) > 0;) out.append(buf, n);
    return {pclose(pipe), out};
}

}  // namespace xylo::test
