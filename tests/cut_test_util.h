// Helpers shared by the tests of cut parts: a part from a mesh made in the test, and a command's
// output (the tests that run meshio, CalculiX or the glTF validator).
#pragma once

#include <cstdio>
#include <string>
#include <utility>

#include "xylo/cut/mesh.h"

namespace xylo::test {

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
