// Files written whole or not at all: write to a temporary in the same folder, then commit;
// and the one writer of text files (reports, TOML, CSV, SVG) on top of it.
#pragma once

#include <atomic>
#include <string>

#include "xylo/core/progress.h"

namespace xylo {

/// Checks that an input file can be read: it exists, is a regular file (not a folder, a device
/// or a pipe) and this process may read it. Throws InputError "PATH: cannot read: REASON".
void checkReadable(const std::string& path);

/// Checks, before any work, that `path` can be written: its folder exists and accepts a new
/// file, and the path is not a folder. Throws InputError naming the path.
void checkWritable(const std::string& path);

/// Checks, before any work, that `folder` can hold new files: it is a folder that accepts them,
/// or it does not exist yet and its nearest existing parent is a folder that accepts new folders.
/// Throws InputError naming the path (a file in the way, a parent that refuses).
void checkFolderWritable(const std::string& folder);

/// "HOST-PID": what every temporary xylo makes carries in its name (".NAME.xylo-tmp-HOST-PID-N"
/// files, ".xylo-cut-HOST-PID-XXXXXX" staging folders), so that one left by a killed process
/// can be told from a live writer's.
std::string temporaryTag();

/// Removes the temporaries in `folder` whose writer, on this host, no longer runs (never a live
/// process's, never another host's). Returns how many were removed.
int removeStaleTemporaries(const std::string& folder);

/// Throws InputError when the file system of `path`'s folder has less than `bytes` (and 5 %)
/// free, with the estimate and what is free in the message; nothing when it cannot tell.
void requireDiskSpace(const std::string& path, double bytes);

/// A file that appears at its path only when complete: write to tempPath(), then commit()
/// fsyncs it, renames it over the path and fsyncs the folder. Destroyed uncommitted, it removes
/// the temporary, so a failure leaves an existing file at the path as it was. The first
/// AtomicFile of a process in a folder removes the folder's stale temporaries.
class AtomicFile {
public:
    explicit AtomicFile(std::string path);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    const std::string& path() const { return mPath; }
    const std::string& tempPath() const { return mTemp; }
    /// Throws Interrupted (and removes the temporary) if `reporter` asks to stop by then.
    void commit(const Reporter* reporter = nullptr);

private:
    std::string mPath, mTemp;
    bool mCommitted = false;
};

/// Writes `contents` to `path` whole or not at all (an AtomicFile): every byte written and
/// checked, then committed. Throws RuntimeError naming the path when writing fails; an existing
/// file at `path` is then left as it was.
void writeFileAtomic(const std::string& path, const std::string& contents);

}  // namespace xylo
