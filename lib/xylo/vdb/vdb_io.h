// Writing .vdb files whole or not at all, with content hashes and a file digest, and reading
// them back verified — or, when xylo cannot vouch for a file's bytes, checked first in a
// separate process where a crash or a runaway allocation cannot take xylo down.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>

#include "xylo/core/atomic_file.h"  // checkWritable

namespace xylo {

/// Writes the grids and file metadata to `path` atomically: a temporary file in the same
/// folder, fsync'd, then renamed over `path`. Each grid and the file get their content hash
/// (vdb_hash.h; the grids' metadata gain it) and the file its digest. On any failure the
/// temporary is removed and an existing `path` is left as it was. If `interrupt` is set by
/// the time the data is on disk, the temporary is removed and Interrupted thrown. A large file
/// (over 64 MB expected) is refused first when its folder's file system lacks the space
/// (vdbFileEstimate). Returns the file's size in bytes; `hashSeconds` (if given) receives the
/// time the hashes and the digest took, `contentHash` (if given) the file's content hash.
uint64_t writeVdbAtomic(const std::string& path, const openvdb::GridPtrVec& grids, const openvdb::MetaMap& metadata,
                        const Reporter* reporter = nullptr, double* hashSeconds = nullptr,
                        std::string* contentHash = nullptr);

/// Writes a .vdb grid by grid, whole or not at all, with the content hashes and digest
/// writeVdbAtomic gives: a merge holds one grid in memory at a time. The file's content hash,
/// which depends on every grid, is written as a placeholder in the file's metadata and filled in
/// by commit(). Destroyed uncommitted, it removes its temporary.
class VdbStreamWriter {
public:
    /// `gridCount`: how many grids add() will be given (the file says it before the first).
    VdbStreamWriter(const std::string& path, const openvdb::MetaMap& metadata, int gridCount);
    ~VdbStreamWriter();
    VdbStreamWriter(const VdbStreamWriter&) = delete;
    VdbStreamWriter& operator=(const VdbStreamWriter&) = delete;
    /// Stamps the grid's content hash into its metadata and writes it; it may be freed after.
    void add(const openvdb::GridBase::Ptr& grid);
    /// Fills in the content hash and the digest, then renames the file into place. Throws
    /// RuntimeError when fewer or more grids than announced were added.
    uint64_t commit(const Reporter* reporter = nullptr);
    const std::string& contentHash() const { return mContentHash; }

private:
    struct Impl;
    std::unique_ptr<Impl> mImpl;
    std::string mContentHash;
};

/// The expected size of a .vdb holding `gridBytes` of grids in memory, when nothing better is
/// known: 0.6 of it (the default config's Blosc-compressed bakes come to 0.57–0.61 of their grids'
/// memory, finer bakes less; xylo plan measures it instead on a calibration bake). The file
/// system's refusal, handled as any failed write, catches what it misses.
inline double vdbFileEstimate(double gridBytes) { return 0.6 * gridBytes; }

/// The bytes each grid takes in a .vdb xylo wrote itself (a calibration bake): from the grid
/// descriptors' offsets, in file order, by name. Not for files from elsewhere (verifyVdb and
/// readVdb read those). Throws RuntimeError naming the path when it cannot be read.
std::vector<std::pair<std::string, uint64_t>> gridFileBytes(const std::string& path);

/// What a check of a .vdb found.
struct VdbCheck {
    enum Verdict { Verified, Unverifiable, Damaged, Unreadable } verdict = Unreadable;
    std::string message;      ///< one line: what was found (without the path)
    std::string contentHash;  ///< the file's content hash, when verified
    std::vector<std::string> grids;
};
const char* verdictName(VdbCheck::Verdict v);  ///< "verified", "unverifiable", "damaged", "unreadable"

/// Checks a .vdb without keeping its grids; never throws for a bad file and never crashes
/// on one. Verified: the file digest matches (the bytes are those xylo wrote) and every content
/// hash matches what is read. Otherwise the file is read in a child process (memory and time
/// limited): Damaged when it carries xylo's hashes and they do not match (naming the grid), or
/// the reader crashed, ran out of its limits or failed on it; Unverifiable when it reads and has
/// no xylo hashes (another tool wrote it).
VdbCheck verifyVdb(const std::string& path);

/// Reads every grid of a .vdb, verified as verifyVdb does; throws InputError naming the file
/// (and the grid) for a missing, damaged or unreadable one. An unverifiable file is read (after
/// the child process read it safely) with `trust` saying so.
struct VdbContents {
    openvdb::GridPtrVec grids;
    openvdb::MetaMap::Ptr metadata;
    VdbCheck::Verdict trust = VdbCheck::Unverifiable;  ///< Verified or Unverifiable
    std::string contentHash;                           ///< when verified
    std::string note;                                  ///< for an unverifiable file: why, one line (no path)
};
VdbContents readVdb(const std::string& path);

/// The executable run as the reader helper (`EXE __check-vdb`): xylo itself. Set by the tests;
/// empty → /proc/self/exe when that is named xylo.
void setVdbCheckExecutable(const std::string& path);
/// The reader's time limit for a small file, in seconds (default 10; 30 s per GB more): a fuzzer,
/// whose inputs are kilobytes, sets it lower than its own per-input timeout.
void setVdbCheckBaseSeconds(int seconds);

/// The helper's side (`xylo __check-vdb`): reads requests from standard input, one JSON object
/// per line ({"path", "limit" bytes, "seconds"}), and for each forks a process that reads the
/// file grid by grid under those limits and reports on standard output ({"reading": NAME}
/// before each grid, then {"result": …}); then says how that process ended ({"ended", "exit",
/// "signal"}). Returns 0 at the end of its input.
int runVdbCheckHelper();

/// Starts OpenVDB once (idempotent).
void initVdb();

}  // namespace xylo
