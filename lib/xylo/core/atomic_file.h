// Files written whole or not at all: write to a temporary in the same folder, then commit;
// and the one writer of text files (reports, TOML, CSV, SVG) on top of it.
#pragma once

#include <atomic>
#include <string>

namespace xylo {

/// Checks, before any work, that `path` can be written: its folder exists and accepts a new
/// file, and the path is not a folder. Throws InputError naming the path.
void checkWritable(const std::string& path);

/// A file that appears at its path only when complete: write to tempPath(), then commit()
/// fsyncs it, renames it over the path and fsyncs the folder. Destroyed uncommitted, it removes
/// the temporary, so a failure leaves an existing file at the path as it was.
class AtomicFile {
public:
    explicit AtomicFile(std::string path);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    const std::string& path() const { return mPath; }
    const std::string& tempPath() const { return mTemp; }
    /// Throws Interrupted (and removes the temporary) if `interrupt` is set by then.
    void commit(const std::atomic<bool>* interrupt = nullptr);

private:
    std::string mPath, mTemp;
    bool mCommitted = false;
};

/// Writes `contents` to `path` whole or not at all (an AtomicFile): every byte written and
/// checked, then committed. Throws RuntimeError naming the path when writing fails; an existing
/// file at `path` is then left as it was.
void writeFileAtomic(const std::string& path, const std::string& contents);

}  // namespace xylo
