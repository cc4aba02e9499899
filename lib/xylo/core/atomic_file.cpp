// Temporary-then-rename writing with fsync of the file and its folder.
#include "xylo/core/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <optional>
#include <set>

#include <fcntl.h>
#include <signal.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include "xylo/core/error.h"
#include "xylo/core/format.h"

namespace xylo {

namespace fs = std::filesystem;

namespace {

std::string parentOf(const std::string& path) {
    const fs::path p(path);
    return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

std::string hostName() {
    char buf[256] = {};
    if (::gethostname(buf, sizeof buf - 1) != 0 || !buf[0]) return "localhost";
    std::string h = buf;
    for (char& c : h)
        if (c == '/' || c == '.') c = '_';  // a name, not a path; the last dot ends a file's name
    return h;
}

std::string temporaryPath(const std::string& path) {
    static std::atomic<unsigned> counter{0};
    const fs::path p(path);
    return (fs::path(parentOf(path)) / ("." + p.filename().string() + ".xylo-tmp-" + temporaryTag() + "-" +
                                        std::to_string(counter++)))
        .string();
}

/// The writer of a temporary's name — (host, pid) — or nullopt for another name. Names end in
/// "HOST-PID-REST", REST without '-' (a counter, or mkdtemp's letters); xylo before 0.2 wrote
/// "PID-N", without the host.
std::optional<std::pair<std::string, long>> writerOf(const std::string& name) {
    size_t at = name.find(".xylo-tmp-");
    size_t start = at == std::string::npos ? std::string::npos : at + 10;
    if (start == std::string::npos && name.rfind(".xylo-cut-", 0) == 0) start = 10;
    if (start == std::string::npos) return std::nullopt;
    const std::string tail = name.substr(start);
    const size_t last = tail.rfind('-');
    if (last == std::string::npos || last == 0) return std::nullopt;
    const size_t before = tail.rfind('-', last - 1);
    const std::string pid = before == std::string::npos ? tail.substr(0, last) : tail.substr(before + 1, last - before - 1);
    if (pid.empty() || pid.size() > 9 || pid.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
    const std::string host = before == std::string::npos ? hostName() : tail.substr(0, before);
    return std::make_pair(host, std::stol(pid));
}

void fsyncPath(const std::string& path, bool directory) {
    const int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
    if (fd < 0) throw RuntimeError(path + ": cannot open to sync: " + std::strerror(errno));
    const int rc = ::fsync(fd);
    const int err = errno;
    ::close(fd);
    if (rc != 0) throw RuntimeError(path + ": fsync failed: " + std::strerror(err));
}

}  // namespace

void checkReadable(const std::string& path) {
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    const char* why = !fs::exists(st)           ? "no such file"
                      : fs::is_directory(st)    ? "is a folder; expected a file"
                      : !fs::is_regular_file(st) ? "not a regular file"
                                                 : nullptr;
    if (why) throw InputError(path + ": cannot read: " + why);
    if (::access(path.c_str(), R_OK) != 0) throw InputError(path + ": cannot read: " + std::strerror(errno));
}

void checkWritable(const std::string& path) {
    if (path.empty()) throw InputError("output: expected a file path");
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw InputError(path + ": is a folder; expected a file path");
    const std::string dir = parentOf(path);
    if (!fs::is_directory(dir, ec)) throw InputError(path + ": cannot write: folder " + dir + " does not exist");
    const std::string probe = temporaryPath(path);
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0) throw InputError(path + ": cannot write in " + dir + ": " + std::strerror(errno));
    ::close(fd);
    ::unlink(probe.c_str());
}

void checkFolderWritable(const std::string& folder) {
    if (folder.empty()) throw InputError("output: expected a folder path");
    std::error_code ec;
    fs::path p = fs::absolute(folder, ec).lexically_normal();
    if (fs::exists(p, ec) && !fs::is_directory(p, ec)) throw InputError(folder + ": is a file; expected a folder");
    while (!p.empty() && !fs::exists(p, ec) && p.has_parent_path() && p.parent_path() != p) p = p.parent_path();
    if (!fs::is_directory(p, ec)) throw InputError(folder + ": cannot make the folder: " + p.string() + " is not a folder");
    if (::access(p.c_str(), W_OK | X_OK) != 0)
        throw InputError(folder + ": cannot write in " + p.string() + ": " + std::strerror(errno));
}

std::string temporaryTag() { return hostName() + "-" + std::to_string(::getpid()); }

int removeStaleTemporaries(const std::string& folder) {
    static const std::string host = hostName();
    const long self = ::getpid();
    int removed = 0;
    std::error_code ec;
    for (fs::directory_iterator it(folder.empty() ? "." : folder, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.empty() || name[0] != '.') continue;
        const auto writer = writerOf(name);
        // Only this machine's writers can be asked whether they live; a live one's (or a pid
        // that is now another process's) is left alone.
        if (!writer || writer->first != host || writer->second == self || writer->second <= 0) continue;
        if (::kill(static_cast<pid_t>(writer->second), 0) == 0 || errno != ESRCH) continue;
        std::error_code rm;
        if (fs::remove_all(it->path(), rm) > 0 && !rm) ++removed;
    }
    return removed;
}

void cleanFolderOnce(const std::string& folder) {
    static std::mutex mutex;
    static std::set<std::string> done;
    std::error_code ec;
    const std::string key = fs::weakly_canonical(folder.empty() ? "." : folder, ec).string();
    {
        std::lock_guard<std::mutex> lock(mutex);
        if (!done.insert(key).second) return;
    }
    removeStaleTemporaries(folder);
}

void requireDiskSpace(const std::string& path, double bytes) {
    struct statvfs st {};
    if (bytes <= 0 || ::statvfs(parentOf(path).c_str(), &st) != 0) return;  // unknown: the write will say
    const double free = static_cast<double>(st.f_bavail) * static_cast<double>(st.f_frsize);
    if (free < bytes * 1.05)
        throw InputError(path + ": not enough disk space: the file needs about " + formatBytes(bytes) +
                         " (estimated), and the file system of " + parentOf(path) + " has " + formatBytes(free) + " free");
}

AtomicFile::AtomicFile(std::string path) : mPath(std::move(path)), mTemp(temporaryPath(mPath)) {
    cleanFolderOnce(parentOf(mPath));
}

AtomicFile::~AtomicFile() {
    if (!mCommitted) ::unlink(mTemp.c_str());
}

void writeFileAtomic(const std::string& path, const std::string& contents) {
    AtomicFile file(path);
    std::FILE* f = std::fopen(file.tempPath().c_str(), "wb");
    if (!f) throw RuntimeError(path + ": cannot create: " + std::strerror(errno));
    const bool written = std::fwrite(contents.data(), 1, contents.size(), f) == contents.size();
    const int err = errno;
    const bool closed = std::fclose(f) == 0;
    if (!written || !closed) throw RuntimeError(path + ": writing failed: " + std::strerror(written ? errno : err));
    file.commit();
}

void AtomicFile::commit(const Reporter* reporter) {
    fsyncPath(mTemp, false);
    throwIfInterrupted(reporter);
    if (std::rename(mTemp.c_str(), mPath.c_str()) != 0)
        throw RuntimeError(mPath + ": cannot rename the finished file into place: " + std::strerror(errno));
    mCommitted = true;
    fsyncPath(parentOf(mPath), true);
}

}  // namespace xylo
