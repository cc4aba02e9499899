// Temporary-then-rename writing with fsync of the file and its folder.
#include "xylo/core/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fcntl.h>
#include <unistd.h>

#include "xylo/core/error.h"

namespace xylo {

namespace fs = std::filesystem;

namespace {

std::string parentOf(const std::string& path) {
    const fs::path p(path);
    return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

std::string temporaryPath(const std::string& path) {
    static std::atomic<unsigned> counter{0};
    const fs::path p(path);
    return (fs::path(parentOf(path)) / ("." + p.filename().string() + ".xylo-tmp-" + std::to_string(getpid()) + "-" +
                                        std::to_string(counter++)))
        .string();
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

AtomicFile::AtomicFile(std::string path) : mPath(std::move(path)), mTemp(temporaryPath(mPath)) {}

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

void AtomicFile::commit(const std::atomic<bool>* interrupt) {
    fsyncPath(mTemp, false);
    if (interrupt && interrupt->load()) throw Interrupted();
    if (std::rename(mTemp.c_str(), mPath.c_str()) != 0)
        throw RuntimeError(mPath + ": cannot rename the finished file into place: " + std::strerror(errno));
    mCommitted = true;
    fsyncPath(parentOf(mPath), true);
}

}  // namespace xylo
