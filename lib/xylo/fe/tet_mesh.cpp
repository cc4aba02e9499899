// Tetrahedralisation by the tetgen program in a child process: .smesh out, .node/.ele back.
#include "xylo/fe/tet_mesh.h"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "xylo/core/error.h"
#include "xylo/core/format.h"

extern char** environ;

namespace xylo {

namespace fs = std::filesystem;

namespace {

/// A fresh folder in the system's temporary directory, removed with everything in it.
class TempFolder {
public:
    TempFolder() {
        std::string pattern = (fs::temp_directory_path() / "xylo_tet_XXXXXX").string();
        if (!mkdtemp(pattern.data()))
            throw RuntimeError("tetgen: cannot make a temporary folder in " + fs::temp_directory_path().string() +
                               ": " + std::strerror(errno));
        mPath = pattern;
    }
    ~TempFolder() {
        std::error_code ec;
        fs::remove_all(mPath, ec);
    }
    TempFolder(const TempFolder&) = delete;
    TempFolder& operator=(const TempFolder&) = delete;
    std::string file(const std::string& name) const { return (fs::path(mPath) / name).string(); }

private:
    std::string mPath;
};

/// %.17g: the file reads back as the same doubles.
std::string exact(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

void writeSmesh(const TriangleMesh& surface, const std::string& path) {
    std::ostringstream os;
    os << "# xylo part surface: points, then triangles (zero-based)\n";
    os << surface.points.size() << " 3 0 0\n";
    for (size_t i = 0; i < surface.points.size(); ++i) {
        const Vec3d& p = surface.points[i];
        os << i << ' ' << exact(p.x) << ' ' << exact(p.y) << ' ' << exact(p.z) << '\n';
    }
    os << surface.triangles.size() << " 0\n";
    for (const auto& t : surface.triangles) os << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
    os << "0\n0\n";  // no holes, no regions
    std::ofstream out(path, std::ios::binary);
    out << os.str();
    out.close();
    if (!out) throw RuntimeError("tetgen: cannot write its input " + path);
}

/// The last `lines` lines of a log file, for messages.
std::string tailOf(const std::string& path, int lines = 6) {
    std::ifstream in(path);
    std::vector<std::string> all;
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) all.push_back(line);
    std::string out;
    for (size_t i = all.size() > size_t(lines) ? all.size() - lines : 0; i < all.size(); ++i)
        out += (out.empty() ? "" : " | ") + all[i];
    return out.empty() ? std::string("(no output)") : out;
}

/// Runs argv with stdout and stderr into `logPath`, stdin from /dev/null. Returns the wait status.
int runChild(const std::vector<std::string>& args, const std::string& logPath, double timeoutSeconds) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, logPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    pid_t pid = 0;
    const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0)
        throw RuntimeError("tetgen: cannot run the program \"" + args[0] + "\": " + std::strerror(rc) +
                           " (install Debian's `tetgen` package, or name the program's path)");
    const auto start = std::chrono::steady_clock::now();
    int status = 0;
    for (;;) {
        const pid_t w = waitpid(pid, &status, WNOHANG);
        if (w == pid) break;
        if (w < 0 && errno != EINTR) throw RuntimeError(std::string("tetgen: waiting for it failed: ") + std::strerror(errno));
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (elapsed > timeoutSeconds) {
            kill(pid, SIGKILL);
            while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
            }
            throw RuntimeError("tetgen: killed after running past its timeout of " + formatNumber(timeoutSeconds) +
                               " s (a smaller volume bound or a coarser surface would help)");
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(elapsed < 0.1 ? 1 : 5));
    }
    return status;
}

/// The data lines of a TetGen file: comments (#) and blank lines skipped.
class TetgenFile {
public:
    TetgenFile(const std::string& path, const std::string& what) : mPath(path), mWhat(what), mIn(path) {
        if (!mIn) throw RuntimeError("tetgen: it exited normally but wrote no " + what + " file (" + path + ")");
    }
    std::istringstream next() {
        for (std::string line; std::getline(mIn, line);) {
            const size_t hash = line.find('#');
            if (hash != std::string::npos) line.resize(hash);
            if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
            return std::istringstream(line);
        }
        garbled("ends early");
        return {};
    }
    [[noreturn]] void garbled(const std::string& why) const {
        throw RuntimeError("tetgen: its " + mWhat + " file " + mPath + " is garbled: " + why);
    }

private:
    std::string mPath, mWhat;
    std::ifstream mIn;
};

void readNodes(const std::string& path, TetMesh& mesh) {
    TetgenFile f(path, ".node");
    auto header = f.next();
    long long count = -1, dim = 0, attributes = 0, markers = 0;
    if (!(header >> count >> dim >> attributes >> markers) || count < 4 || dim != 3 || attributes < 0)
        f.garbled("expected the header \"<points> 3 <attributes> <markers>\" with at least 4 points");
    mesh.points.resize(size_t(count));
    for (long long i = 0; i < count; ++i) {
        auto line = f.next();
        long long index = -1;
        Vec3d p;
        if (!(line >> index >> p.x >> p.y >> p.z) || index != i || !std::isfinite(p.x + p.y + p.z))
            f.garbled("point " + std::to_string(i) + ": expected \"" + std::to_string(i) + " x y z\"");
        mesh.points[size_t(i)] = p;
    }
}

void readElements(const std::string& path, TetMesh& mesh) {
    TetgenFile f(path, ".ele");
    auto header = f.next();
    long long count = -1, corners = 0;
    if (!(header >> count >> corners) || count < 1 || (corners != 4 && corners != 10))
        f.garbled("expected the header \"<tetrahedra> 4 <attributes>\" with at least one tetrahedron");
    mesh.tets.resize(size_t(count));
    const size_t n = mesh.points.size();
    for (long long i = 0; i < count; ++i) {
        auto line = f.next();
        long long index = -1, v[4];
        if (!(line >> index >> v[0] >> v[1] >> v[2] >> v[3]) || index != i)
            f.garbled("tetrahedron " + std::to_string(i) + ": expected \"" + std::to_string(i) + " a b c d\"");
        std::array<uint32_t, 4> t;
        for (int k = 0; k < 4; ++k) {
            if (v[k] < 0 || size_t(v[k]) >= n) f.garbled("tetrahedron " + std::to_string(i) + " names a missing point");
            t[k] = uint32_t(v[k]);
        }
        const auto& P = mesh.points;
        const double vol = tetVolume(P[t[0]], P[t[1]], P[t[2]], P[t[3]]);
        if (vol < 0) std::swap(t[0], t[1]);  // this module's orientation, whatever TetGen's
        if (vol == 0) f.garbled("tetrahedron " + std::to_string(i) + " is flat");
        mesh.tets[size_t(i)] = t;
    }
}

}  // namespace

double tetVolume(const Vec3d& p0, const Vec3d& p1, const Vec3d& p2, const Vec3d& p3) {
    return dot(cross(p1 - p0, p2 - p0), p3 - p0) / 6.0;
}

double totalVolume(const TetMesh& mesh) {
    double sum = 0;
    for (const auto& t : mesh.tets) sum += tetVolume(mesh.points[t[0]], mesh.points[t[1]], mesh.points[t[2]], mesh.points[t[3]]);
    return sum;
}

std::string tetgenSwitches(const TetOptions& o) {
    std::string s = "-p";
    if (o.radiusEdgeRatio > 0) s += "q" + formatNumber(o.radiusEdgeRatio);
    if (o.tetSizeMm > 0) s += "a" + formatNumber(o.tetSizeMm * o.tetSizeMm * o.tetSizeMm / (6 * std::sqrt(2.0)));
    if (o.keepSurface) s += "Y";
    s += "z";
    return s;
}

TetMesh tetrahedralize(const TriangleMesh& surface, const TetOptions& o) {
    if (surface.triangles.size() < 4 || surface.points.size() < 4)
        throw InputError("tetgen: the surface has " + std::to_string(surface.triangles.size()) +
                         " triangles; a closed solid needs at least 4");
    if (!(o.tetSizeMm >= 0) || !std::isfinite(o.tetSizeMm))
        throw InputError::forParameter("TetOptions::tetSizeMm", "expected a size in mm >= 0 (0: no bound), got " + formatNumber(o.tetSizeMm));
    if (o.radiusEdgeRatio != 0 && !(o.radiusEdgeRatio >= 1.0))
        throw InputError("tet radius-edge bound: expected a number >= 1 (TetGen needs about 1.1 or more), got " +
                         formatNumber(o.radiusEdgeRatio));
    TempFolder folder;
    const std::string input = folder.file("part.smesh"), log = folder.file("tetgen.log");
    writeSmesh(surface, input);
    const auto start = std::chrono::steady_clock::now();
    const int status = runChild({o.program, tetgenSwitches(o), input}, log, o.timeoutSeconds);
    TetMesh mesh;
    mesh.tetgenSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (WIFSIGNALED(status)) {
        const int sig = WTERMSIG(status);
        throw InputError("tetgen: crashed on the surface (signal " + std::to_string(sig) + ", " + strsignal(sig) +
                         "; a self-intersecting or flat surface does this): " + tailOf(log));
    }
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        // 127: the shell's "not found", as posix_spawnp reports a missing program on some systems.
        if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
            throw RuntimeError("tetgen: cannot run the program \"" + o.program + "\" (exit status 127): " + tailOf(log));
        throw InputError("tetgen: refused the surface (exit status " +
                         std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "): " + tailOf(log));
    }
    readNodes(folder.file("part.1.node"), mesh);
    readElements(folder.file("part.1.ele"), mesh);
    return mesh;
}

}  // namespace xylo
