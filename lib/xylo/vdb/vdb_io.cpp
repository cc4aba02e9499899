// Atomic .vdb writing (temporary file, content hashes, digest, fsync, rename) and verified
// reading, with a child process for files whose bytes xylo cannot vouch for.
#include "xylo/vdb/vdb_io.h"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iostream>
#include <mutex>

#include <fcntl.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include <openvdb/io/GridDescriptor.h>
#include <openvdb/io/Stream.h>
#include <openvdb/io/io.h>
#include <set>

#include "xylo/vdb/vdb_hash.h"
#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"

namespace xylo {

namespace fs = std::filesystem;

void initVdb() {
    static const bool once = [] {
        openvdb::initialize();
        return true;
    }();
    (void)once;
}

uint64_t writeVdbAtomic(const std::string& path, const openvdb::GridPtrVec& grids, const openvdb::MetaMap& metadata,
                        const Reporter* reporter, double* hashSeconds, std::string* contentHash) {
    initVdb();
    double memory = 0;
    for (const auto& g : grids) memory += static_cast<double>(g->memUsage());
    if (vdbFileEstimate(memory) > 64e6) requireDiskSpace(path, vdbFileEstimate(memory));
    AtomicFile out(path);
    openvdb::MetaMap meta(metadata);
    using Clock = std::chrono::steady_clock;
    const auto h0 = Clock::now();
    stampContentHashes(grids, meta);
    double hashing = std::chrono::duration<double>(Clock::now() - h0).count();
    try {
        openvdb::io::File file(out.tempPath());
        file.setCompression(openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
        file.write(grids, meta);
        file.close();
    } catch (const openvdb::Exception& e) {
        throw RuntimeError(path + ": writing failed: " + e.what());
    }
    const auto h1 = Clock::now();
    writeFileDigest(out.tempPath());
    hashing += std::chrono::duration<double>(Clock::now() - h1).count();
    if (hashSeconds) *hashSeconds = hashing;
    if (contentHash) *contentHash = meta.metaValue<std::string>(kContentHashKey);
    out.commit(reporter);
    std::error_code ec;
    return fs::file_size(path, ec);
}

namespace {

/// OpenVDB's archive writer, a grid at a time: its header, the file's metadata and the grid
/// count first, then each grid as Archive::write writes it (descriptor, metadata, transform,
/// topology, buffers), through the protected interface io::File and io::Stream are made of.
class GridByGridArchive final : public openvdb::io::Archive {
public:
    void begin(std::ostream& os, const openvdb::MetaMap& metadata, int gridCount) {
        mStreamMetadata = std::make_shared<openvdb::io::StreamMetadata>();
        openvdb::io::setStreamMetadataPtr(os, mStreamMetadata, /*transfer=*/false);
        openvdb::io::setDataCompression(os, compression());
        openvdb::io::setWriteGridStatsMetadata(os, isGridStatsMetadataEnabled());
        writeHeader(os, /*seekable=*/true);
        metadata.writeMeta(os);
        const int32_t count = gridCount;
        os.write(reinterpret_cast<const char*>(&count), sizeof count);
    }
    void add(std::ostream& os, const openvdb::GridBase::ConstPtr& grid) {
        openvdb::io::GridDescriptor gd(grid->getName(), grid->type(), grid->saveFloatAsHalf());
        writeGrid(gd, grid, os, /*seekable=*/true);
        openvdb::io::setDataCompression(os, compression());  // mask compression is set per grid
    }

private:
    openvdb::io::StreamMetadata::Ptr mStreamMetadata;
};

}  // namespace

namespace {

/// OpenVDB's archive reader as far as the grid descriptors: their offsets give each grid's size.
class DescriptorReader final : public openvdb::io::Archive {
public:
    /// `streamMetadata` must outlive `is` (the stream keeps a pointer to it).
    std::vector<std::pair<std::string, uint64_t>> sizes(std::istream& is, openvdb::io::StreamMetadata::Ptr streamMetadata) {
        readHeader(is);
        if (!inputHasGridOffsets()) throw RuntimeError("the file has no grid offsets (an old format)");
        // Tagged as io::File::open tags its stream: the version, compression and metadata the
        // descriptors and the file's metadata are read with.
        streamMetadata->setSeekable(true);
        openvdb::io::setStreamMetadataPtr(is, streamMetadata, /*transfer=*/false);
        setFormatVersion(is);
        setLibraryVersion(is);
        setDataCompression(is);
        openvdb::MetaMap meta;
        meta.readMeta(is);
        const int32_t count = readGridCount(is);
        std::vector<std::pair<std::string, uint64_t>> out;
        for (int32_t i = 0; i < count && is; ++i) {
            openvdb::io::GridDescriptor gd;
            gd.read(is);
            out.emplace_back(openvdb::io::GridDescriptor::stripSuffix(gd.uniqueName()),
                             static_cast<uint64_t>(std::max<int64_t>(0, gd.getEndPos() - gd.getGridPos())));
            gd.seekToEnd(is);
        }
        return out;
    }
};

}  // namespace

std::vector<std::pair<std::string, uint64_t>> gridFileBytes(const std::string& path) {
    initVdb();
    const auto streamMetadata = std::make_shared<openvdb::io::StreamMetadata>();
    std::ifstream is(path, std::ios::binary);
    if (!is) throw RuntimeError(path + ": cannot read");
    std::vector<std::pair<std::string, uint64_t>> out;
    try {
        DescriptorReader reader;
        out = reader.sizes(is, streamMetadata);
    } catch (const openvdb::Exception& e) {
        throw RuntimeError(path + ": cannot read its grid descriptors: " + e.what());
    } catch (const RuntimeError& e) {
        throw RuntimeError(path + ": cannot read its grid descriptors: " + e.what());
    }
    if (!is) throw RuntimeError(path + ": cannot read its grid descriptors (the file ends early)");
    return out;
}

struct VdbStreamWriter::Impl {
    explicit Impl(const std::string& path) : file(path) {}
    AtomicFile file;
    std::ofstream os;
    GridByGridArchive archive;
    openvdb::MetaMap metadata;
    std::vector<Hash128> hashes;
    std::set<std::string> names;
    int announced = 0;
};

VdbStreamWriter::VdbStreamWriter(const std::string& path, const openvdb::MetaMap& metadata, int gridCount)
    : mImpl(std::make_unique<Impl>(path)) {
    initVdb();
    Impl& m = *mImpl;
    m.metadata = metadata;
    m.metadata.removeMeta(kContentHashKey);
    m.metadata.removeMeta(kFileDigestKey);
    openvdb::MetaMap written(m.metadata);
    written.insertMeta(kContentHashKey, openvdb::StringMetadata(kContentHashPlaceholder));
    written.insertMeta(kFileDigestKey, openvdb::StringMetadata(std::string(32, '0')));
    m.announced = gridCount;
    m.os.open(m.file.tempPath(), std::ios::binary | std::ios::trunc);
    if (!m.os) throw RuntimeError(path + ": cannot write: " + std::strerror(errno));
    try {
        m.archive.setCompression(openvdb::io::COMPRESS_BLOSC | openvdb::io::COMPRESS_ACTIVE_MASK);
        m.archive.begin(m.os, written, gridCount);
    } catch (const openvdb::Exception& e) {
        throw RuntimeError(path + ": writing failed: " + e.what());
    }
}

VdbStreamWriter::~VdbStreamWriter() = default;

void VdbStreamWriter::add(const openvdb::GridBase::Ptr& grid) {
    Impl& m = *mImpl;
    if (!m.names.insert(grid->getName()).second)
        throw RuntimeError(m.file.path() + ": grid " + grid->getName() + " added twice");
    const std::optional<Hash128> h = gridContentHash(*grid);
    if (!h) throw RuntimeError("grid " + grid->getName() + ": type " + grid->type() + " cannot be hashed");
    grid->insertMeta(kContentHashKey, openvdb::StringMetadata(h->hex()));
    m.hashes.push_back(*h);
    try {
        m.archive.add(m.os, grid);
    } catch (const openvdb::Exception& e) {
        throw RuntimeError(m.file.path() + ": writing failed: " + e.what());
    }
    if (!m.os) throw RuntimeError(m.file.path() + ": writing failed: " + std::strerror(errno));
}

uint64_t VdbStreamWriter::commit(const Reporter* reporter) {
    Impl& m = *mImpl;
    if (static_cast<int>(m.hashes.size()) != m.announced)
        throw RuntimeError(m.file.path() + ": " + std::to_string(m.hashes.size()) + " grids written, " +
                           std::to_string(m.announced) + " announced");
    m.os.close();
    if (!m.os) throw RuntimeError(m.file.path() + ": writing failed: " + std::strerror(errno));
    const Hash128 file = fileContentHash(m.hashes, m.metadata);
    writeFileContentHash(m.file.tempPath(), file);
    writeFileDigest(m.file.tempPath());
    m.file.commit(reporter);
    mContentHash = file.hex();
    std::error_code ec;
    return fs::file_size(m.file.path(), ec);
}

const char* verdictName(VdbCheck::Verdict v) {
    switch (v) {
        case VdbCheck::Verified: return "verified";
        case VdbCheck::Unverifiable: return "unverifiable";
        case VdbCheck::Damaged: return "damaged";
        case VdbCheck::Unreadable: return "unreadable";
    }
    return "unreadable";
}

namespace {

int& vdbCheckBaseSeconds() {
    static int seconds = 10;
    return seconds;
}

std::string& checkExecutable() {
    static std::string path;
    return path;
}

struct Parsed {
    openvdb::GridPtrVec grids;
    openvdb::MetaMap::Ptr metadata;
};

/// A file whose bytes are those xylo wrote, in its own order of grids (OpenVDB's stream reader;
/// a stream that throws at its end, should a file still end early).
Parsed parseVouched(const std::string& path) {
    initVdb();
    Parsed p;
    std::ifstream in(path, std::ios::binary);
    in.exceptions(std::ios::failbit | std::ios::badbit | std::ios::eofbit);
    openvdb::io::Stream stream(in, /*delayLoad=*/false);
    p.metadata = stream.getMetadata();
    p.grids = *stream.getGrids();
    return p;
}

/// OpenVDB's file reader, grid by grid (`before` is told each grid's name first), in name
/// order: how the reader process reads a file xylo cannot vouch for, and then xylo too.
Parsed parse(const std::string& path, const std::function<void(const std::string&)>& before = {}) {
    initVdb();
    Parsed p;
    openvdb::io::File file(path);
    file.open(/*delayLoad=*/false);
    p.metadata = file.getMetadata();
    std::vector<std::string> names;
    for (auto it = file.beginName(); it != file.endName(); ++it) names.push_back(it.gridName());
    for (const std::string& name : names) {
        if (before) before(name);
        p.grids.push_back(file.readGrid(name));
    }
    file.close();
    return p;
}

std::string storedHash(const openvdb::MetaMap& m) {
    if (auto s = m.getMetadata<openvdb::StringMetadata>(kContentHashKey)) return s->value();
    return {};
}

/// What the content hashes say of a parsed file.
struct Findings {
    bool fileHash = false;          ///< the file carries its content hash
    bool gridHashes = false;        ///< some grid carries its own
    std::string mismatchGrid;       ///< the first grid whose content is not its hash
    bool fileHashMatches = false;   ///< the file's hash is what its grids and metadata give
    std::string contentHash;        ///< as stored
};

Findings examine(const Parsed& p) {
    Findings f;
    f.contentHash = storedHash(*p.metadata);
    f.fileHash = !f.contentHash.empty();
    std::vector<Hash128> hashes;
    bool all = true;
    for (const auto& g : p.grids) {
        const std::string stored = storedHash(*g);
        const std::optional<Hash128> h = gridContentHash(*g);
        if (!stored.empty()) {
            f.gridHashes = true;
            if ((!h || h->hex() != stored) && f.mismatchGrid.empty()) f.mismatchGrid = g->getName();
        }
        if (h) hashes.push_back(*h);
        else all = false;
    }
    if (f.fileHash && all) f.fileHashMatches = fileContentHash(hashes, *p.metadata).hex() == f.contentHash;
    return f;
}

std::vector<std::string> gridNames(const Parsed& p) {
    std::vector<std::string> names;
    for (const auto& g : p.grids) names.push_back(g->getName());
    return names;
}

std::string shortened(std::string what) {
    if (what.size() > 200) what = what.substr(0, 200) + "…";
    return what;
}

/// What the child process said, or how it ended.
struct ChildReport {
    bool finished = false;        ///< printed its result
    std::string crash;            ///< how it ended when not: "crashed (SIGSEGV)", "did not finish in 30 s", …
    std::string lastGrid;         ///< the grid it was reading last
    nlohmann::json result;
};

uint64_t physicalMemory() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
    return pages > 0 && size > 0 ? static_cast<uint64_t>(pages) * static_cast<uint64_t>(size) : (8ull << 30);
}

std::string signalName(int sig) {
    const char* name = sigabbrev_np(sig);
    return name ? std::string("SIG") + name : "signal " + std::to_string(sig);
}

/// The reader process: `xylo __check-vdb`, started once and kept. It forks a fresh process
/// of its own for each file (it never starts a thread, so forking it is safe), which reads the
/// file under memory and time limits and reports on the shared pipe; the helper then says how
/// that process ended. A crash costs one fork, not a program start (which is 60 ms or more).
class ReaderHelper {
public:
    ~ReaderHelper() { stop(); }

    ChildReport check(const std::string& path, uint64_t limitBytes, int seconds) {
        std::lock_guard<std::mutex> lock(mMutex);
        for (int attempt = 0; attempt < 2; ++attempt) {
            if (mPid <= 0) start();
            const std::string request =
                nlohmann::json{{"path", path}, {"limit", limitBytes}, {"seconds", seconds}}.dump(
                    -1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
            if (!writeAll(request)) {  // the helper is gone: start another
                stop();
                continue;
            }
            ChildReport r;
            // The helper's own timer kills a reader at `seconds`; this one only guards against a
            // helper that stopped answering.
            const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(seconds + 30);
            for (;;) {
                std::string line;
                const int got = readLine(line, deadline);
                if (got <= 0) {  // the helper died or hung: report, and start afresh next time
                    stop();
                    if (got == 0 && attempt == 0 && r.lastGrid.empty() && !r.finished) break;  // died before: retry
                    r.finished = false;
                    r.crash = got < 0 ? "did not answer in " + std::to_string(seconds + 30) + " s" : "ended without a report";
                    return r;
                }
                // (From the first brace: anything the reader's libraries wrote before it is not ours.)
                const size_t brace = line.find('{');
                if (brace == std::string::npos) continue;
                const auto j = nlohmann::json::parse(line.substr(brace), nullptr, false);
                if (j.is_discarded() || !j.is_object()) continue;
                if (j.contains("reading") && j["reading"].is_string()) r.lastGrid = j["reading"];
                if (j.contains("result")) r.result = j["result"], r.finished = true;
                if (j.contains("ended")) {
                    const int sig = j.value("signal", 0), code = j.value("exit", 0);
                    if (sig == SIGALRM || sig == SIGXCPU || sig == SIGKILL)  // SIGKILL: past the hard CPU limit
                        r.crash = "did not finish in " + std::to_string(seconds) + " s";
                    else if (sig != 0) r.crash = "crashed (" + signalName(sig) + ")";
                    else if (!r.finished) r.crash = "ended without a report (exit " + std::to_string(code) + ")";
                    if (!r.crash.empty()) r.finished = false;
                    return r;
                }
            }
        }
        ChildReport r;
        r.crash = "could not be started (" + executable() + ")";
        return r;
    }

private:
    static std::string executable() {
        std::string exe = checkExecutable();
        if (exe.empty()) {
            std::error_code ec;
            const fs::path self = fs::read_symlink("/proc/self/exe", ec);
            if (!ec && self.filename() == "xylo") exe = self.string();
        }
        if (exe.empty()) throw RuntimeError("internal: no xylo executable set to read unverified .vdb files in");
        return exe;
    }

    void start() {
        const std::string exe = executable();
        int in[2], out[2];
        if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0)
            throw RuntimeError(std::string("cannot make a pipe: ") + std::strerror(errno));
        const pid_t pid = ::fork();
        if (pid < 0) throw RuntimeError(std::string("cannot start the reader process: ") + std::strerror(errno));
        if (pid == 0) {  // only async-signal-safe calls until exec
            ::dup2(in[0], 0);
            ::dup2(out[1], 1);
            const int null = ::open("/dev/null", O_WRONLY);
            if (null >= 0) ::dup2(null, 2);
            const char* argv[] = {exe.c_str(), "__check-vdb", nullptr};
            ::execv(exe.c_str(), const_cast<char* const*>(argv));
            ::_exit(127);
        }
        ::close(in[0]);
        ::close(out[1]);
        mPid = pid;
        mTo = in[1];
        mFrom = out[0];
        mBuffer.clear();
        // A reader that dies must not kill the writer with SIGPIPE.
        static const bool ignored = [] {
            struct sigaction sa {};
            sa.sa_handler = SIG_IGN;
            ::sigaction(SIGPIPE, &sa, nullptr);
            return true;
        }();
        (void)ignored;
    }

    void stop() {
        if (mTo >= 0) ::close(mTo);
        if (mFrom >= 0) ::close(mFrom);
        mTo = mFrom = -1;
        if (mPid > 0) {
            ::kill(mPid, SIGKILL);
            while (::waitpid(mPid, nullptr, 0) < 0 && errno == EINTR) {
            }
        }
        mPid = -1;
    }

    bool writeAll(const std::string& s) {
        size_t done = 0;
        while (done < s.size()) {
            const ssize_t n = ::write(mTo, s.data() + done, s.size() - done);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) return false;
            done += static_cast<size_t>(n);
        }
        return true;
    }

    /// 1: a line; 0: the helper closed its end; −1: nothing by the deadline.
    int readLine(std::string& line, std::chrono::steady_clock::time_point deadline) {
        for (;;) {
            const size_t nl = mBuffer.find('\n');
            if (nl != std::string::npos) {
                line = mBuffer.substr(0, nl);
                mBuffer.erase(0, nl + 1);
                return 1;
            }
            if (mBuffer.size() > (16u << 20)) return 0;  // a report is small; this is not one
            const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
            if (left.count() <= 0) return -1;
            pollfd pfd{mFrom, POLLIN, 0};
            const int n = ::poll(&pfd, 1, static_cast<int>(std::min<int64_t>(left.count(), 1000)));
            if (n < 0 && errno != EINTR) return 0;
            if (n <= 0) continue;
            char buf[4096];
            const ssize_t got = ::read(mFrom, buf, sizeof buf);
            if (got < 0 && errno == EINTR) continue;
            if (got <= 0) return 0;
            mBuffer.append(buf, static_cast<size_t>(got));
        }
    }

    std::mutex mMutex;
    pid_t mPid = -1;
    int mTo = -1, mFrom = -1;
    std::string mBuffer;
};

ChildReport runChild(const std::string& path) {
    static ReaderHelper helper;
    std::error_code ec;
    const uint64_t bytes = fs::file_size(path, ec);
    // Memory: 64 bytes per byte of file (Blosc rarely does better than 20:1 on grids) plus 2 GiB,
    // between 4 GiB and 80 % of the machine. Time: 10 s plus 30 s per GB (a good file reads at
    // the disk's speed; a damaged 11-kB one was seen to keep OpenVDB reading past its end for 26 s).
    const uint64_t limit = std::clamp<uint64_t>(64 * bytes + (2ull << 30), 4ull << 30, physicalMemory() / 10 * 8);
    const int seconds = vdbCheckBaseSeconds() + static_cast<int>(30.0 * static_cast<double>(bytes) / 1e9);
    return helper.check(path, limit, seconds);
}

/// The whole check; `keep` receives the grids when the file may be used.
VdbCheck check(const std::string& path, Parsed* keep) {
    VdbCheck c;
    std::error_code ec;
    if (!fs::exists(path, ec)) return c.message = "no such file", c;
    if (fs::is_directory(path, ec)) return c.message = "is a folder; expected a .vdb file", c;
    if (!fs::is_regular_file(path, ec)) return c.message = "not a regular file", c;
    if (::access(path.c_str(), R_OK) != 0) return c.message = std::string("cannot read: ") + std::strerror(errno), c;

    DigestCheck digest;
    try {
        digest = checkFileDigest(path);
    } catch (const std::exception& e) {
        return c.message = shortened(e.what()), c;
    }
    if (digest.status == DigestCheck::Match) {
        // The bytes are those xylo wrote: read them here.
        Parsed p;
        try {
            p = parseVouched(path);
        } catch (const std::exception& e) {
            c.verdict = VdbCheck::Damaged;
            return c.message = "its digest matches but OpenVDB cannot read it (" + shortened(e.what()) + ")", c;
        }
        const Findings f = examine(p);
        c.grids = gridNames(p);
        if (!f.mismatchGrid.empty() || !f.fileHashMatches) {
            c.verdict = VdbCheck::Damaged;
            c.message = !f.mismatchGrid.empty() ? "grid '" + f.mismatchGrid + "' does not read as its content hash says"
                                                : "its metadata do not read as its content hash says";
            return c;
        }
        c.verdict = VdbCheck::Verified;
        c.contentHash = f.contentHash;
        c.message = "file digest and content hashes match";
        if (keep) *keep = std::move(p);
        return c;
    }

    // Not vouched for: read it in a child process first.
    const ChildReport child = runChild(path);
    const std::string where = child.lastGrid.empty() ? std::string(" in its header") : " in grid '" + child.lastGrid + "'";
    const std::string digestSays = digest.status == DigestCheck::Mismatch ? "its bytes are not those xylo wrote (the file digest does not match); " : "";
    if (!child.finished) {
        c.verdict = digest.status == DigestCheck::Mismatch ? VdbCheck::Damaged : VdbCheck::Unreadable;
        c.message = digestSays + "the file is corrupt: the reader " + child.crash + where;
        return c;
    }
    const nlohmann::json& r = child.result;
    if (r.contains("error")) {
        c.verdict = digest.status == DigestCheck::Mismatch ? VdbCheck::Damaged : VdbCheck::Unreadable;
        const std::string what = r["error"].is_string() ? r["error"].get<std::string>() : "?";
        c.message = digestSays + "not a readable .vdb file (OpenVDB fails" + where + ": " + shortened(what) + ")";
        return c;
    }
    for (const auto& g : r.value("grids", nlohmann::json::array())) c.grids.push_back(g.get<std::string>());
    const std::string mismatch = r.value("mismatch_grid", "");
    if (digest.status == DigestCheck::Mismatch) {
        c.verdict = VdbCheck::Damaged;
        const char* since = " (damaged, or changed by another tool since)";
        c.message = !mismatch.empty() ? "grid '" + mismatch + "' is not what xylo wrote (its content hash does not match)" + since
                    : r.value("file_hash", false) && !r.value("file_hash_matches", false)
                        ? std::string("its metadata are not what xylo wrote (the content hash does not match)") + since
                        : "its bytes are not those xylo wrote (the file digest does not match), though every grid's "
                          "content hash does: the header, a grid offset or unused bytes changed (or another tool "
                          "re-saved the file)";
        return c;
    }
    if (r.value("file_hash", false)) {
        c.verdict = VdbCheck::Damaged;
        c.message = !mismatch.empty() ? "grid '" + mismatch + "' is not what xylo wrote, and the file digest is missing"
                                      : "it carries xylo's content hash but its file digest is missing or damaged";
        return c;
    }
    // Another tool's file (or a grid xylo hashed, re-saved by another tool): it reads safely.
    Parsed p;
    try {
        if (keep) p = parse(path);
    } catch (const std::exception& e) {
        c.message = "not a readable .vdb file (" + shortened(e.what()) + ")";
        return c;
    }
    c.verdict = VdbCheck::Unverifiable;
    c.message = "no xylo content hash or file digest (written by another tool): read safely, but unverified";
    if (!mismatch.empty()) c.message += "; grid '" + mismatch + "' was changed since xylo hashed it";
    if (keep) *keep = std::move(p);
    return c;
}

}  // namespace

void setVdbCheckExecutable(const std::string& path) { checkExecutable() = path; }
void setVdbCheckBaseSeconds(int seconds) { vdbCheckBaseSeconds() = std::max(1, seconds); }

namespace {

/// One file, in a process of its own (forked by the helper).
/// One report line on `fd`, whole (a line at a time, so that nothing can come between its parts).
void say(int fd, const nlohmann::json& j) {
    const std::string line = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
    for (size_t done = 0; done < line.size();) {
        const ssize_t n = ::write(fd, line.data() + done, line.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) return;
        done += static_cast<size_t>(n);
    }
}

/// The reader's report goes to `fd`: its standard output is /dev/null by then, as OpenVDB writes
/// warnings there ("multi-buffer trees are no longer supported", in colour, without a newline at
/// the end), which once joined the next report line and hid it from the helper's reader.
void reportOn(const std::string& path, int fd) {
    nlohmann::json result;
    try {
        const Parsed p = parse(path, [fd](const std::string& name) { say(fd, {{"reading", name}}); });
        const Findings f = examine(p);
        result = {{"grids", gridNames(p)},
                  {"file_hash", f.fileHash},
                  {"file_hash_matches", f.fileHashMatches},
                  {"grid_hashes", f.gridHashes},
                  {"mismatch_grid", f.mismatchGrid}};
    } catch (const std::exception& e) {
        result = {{"error", std::string(e.what())}};
    }
    say(fd, {{"result", result}});
}

}  // namespace

int runVdbCheckHelper() {
    initVdb();  // once, before any fork; no thread is ever started here
    std::string line;
    while (std::getline(std::cin, line)) {
        const auto req = nlohmann::json::parse(line, nullptr, false);
        if (req.is_discarded() || !req.is_object() || !req.contains("path") || !req["path"].is_string()) {
            std::cout << nlohmann::json{{"ended", true}, {"exit", 2}, {"signal", 0}}.dump() << std::endl;
            continue;
        }
        const std::string path = req["path"];
        const uint64_t limit = req.value("limit", uint64_t(4) << 30);
        const unsigned seconds = req.value("seconds", 30u);
        std::cout.flush();
        const pid_t pid = ::fork();
        if (pid == 0) {
#if !XYLO_SANITIZED  // a sanitizer's shadow memory is terabytes of address space already
            rlimit as{};  // the limit, or the one this process was given if that is lower
            ::getrlimit(RLIMIT_AS, &as);
            as.rlim_cur = std::min<rlim_t>(as.rlim_cur, limit);
            ::setrlimit(RLIMIT_AS, &as);
#else
            (void)limit;
#endif
            const rlimit core{0, 0};
            ::setrlimit(RLIMIT_CORE, &core);
            // A reader that spins ends by its CPU time (SIGXCPU, then SIGKILL a second later: no
            // handler can keep it), one that waits by SIGALRM. Both to their default action, whatever
            // the host process installed (libFuzzer catches SIGALRM for its own timeouts).
            ::signal(SIGALRM, SIG_DFL);
            ::signal(SIGXCPU, SIG_DFL);
            const rlimit cpu{seconds, seconds + 1};
            ::setrlimit(RLIMIT_CPU, &cpu);
            ::alarm(seconds);
            const int report = ::dup(1);
            const int null = ::open("/dev/null", O_WRONLY);
            if (report >= 0 && null >= 0) ::dup2(null, 1);
            reportOn(path, report >= 0 ? report : 1);
            ::_exit(0);
        }
        int status = 0;
        if (pid > 0)
            while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
            }
        const int sig = pid > 0 && WIFSIGNALED(status) ? WTERMSIG(status) : 0;
        const int code = pid < 0 ? 126 : WIFEXITED(status) ? WEXITSTATUS(status) : 0;
        std::cout << nlohmann::json{{"ended", true}, {"exit", code}, {"signal", sig}}.dump() << std::endl;
    }
    return 0;
}

VdbCheck verifyVdb(const std::string& path) { return check(path, nullptr); }

VdbContents readVdb(const std::string& path) {
    Parsed p;
    const VdbCheck c = check(path, &p);
    if (c.verdict != VdbCheck::Verified && c.verdict != VdbCheck::Unverifiable)
        throw InputError(path + ": " + (c.verdict == VdbCheck::Damaged ? "damaged: " : "") + c.message);
    VdbContents out;
    out.grids = std::move(p.grids);
    out.metadata = p.metadata ? p.metadata : std::make_shared<openvdb::MetaMap>();
    out.trust = c.verdict;
    out.contentHash = c.contentHash;
    if (c.verdict == VdbCheck::Unverifiable) out.note = c.message;
    return out;
}

}  // namespace xylo
