// Integrity of .vdb files: a content hash of each grid and of the file, independent of
// OpenVDB's random UUIDs and of compression, and a digest of the file's bytes.
//
// Two records, because they answer two questions. The content hash (XXH3-128) says what a file
// holds: each grid's name, type, transform, metadata, topology and values as saved (half floats
// rounded as OpenVDB rounds them), and the file's metadata, in a fixed order; it is equal
// between builds, thread counts and compressions, and is what determinism is checked with. The
// file digest (XXH3-128 of every byte of the file, its own 32 characters read as '0') says the
// bytes are those xylo wrote: a change anywhere — a UUID, a grid offset, a padding byte the
// reader never looks at — is found before OpenVDB parses anything.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>

namespace xylo {

/// Metadata names: the file's and each grid's content hash, and the file digest.
inline constexpr const char* kContentHashKey = "xylo:content_hash";
inline constexpr const char* kFileDigestKey = "xylo:file_digest";

struct Hash128 {
    uint64_t high = 0, low = 0;
    std::string hex() const;  ///< 32 lower-case hex digits
    static std::optional<Hash128> parse(const std::string& hex);
    bool operator==(const Hash128& o) const { return high == o.high && low == o.low; }
    bool operator!=(const Hash128& o) const { return !(*this == o); }
};

/// The content hash of one grid as it will read back from a file; nullopt for a grid type
/// OpenVDB's standard list does not hold (point data, say). Metadata OpenVDB adds on writing
/// (file_*) and the grid's own kContentHashKey are left out.
std::optional<Hash128> gridContentHash(const openvdb::GridBase& grid);

/// The file's content hash: its grids' hashes (sorted: whatever order a reader lists them in) and its metadata (all but
/// kContentHashKey and kFileDigestKey) in name order.
Hash128 fileContentHash(const std::vector<Hash128>& gridHashes, const openvdb::MetaMap& metadata);

/// Stamps each grid's content hash and the file's into the metadata, with a placeholder for
/// the digest; the grids' hashes are computed in parallel. Throws for an unhashable grid type.
void stampContentHashes(const openvdb::GridPtrVec& grids, openvdb::MetaMap& metadata);

/// Fills in the placeholder of a just-written file with the digest of its bytes. Throws
/// RuntimeError when the file has no placeholder or cannot be rewritten.
void writeFileDigest(const std::string& path);

/// The placeholder the file's content hash is written as when it is not yet known (a file
/// written grid by grid), and its filling-in: the first string record named kContentHashKey
/// within the file's first `searchBytes` (its metadata) gets `hash`. Throws RuntimeError when
/// there is none.
extern const std::string kContentHashPlaceholder;
void writeFileContentHash(const std::string& path, const Hash128& hash, size_t searchBytes = 64u << 20);

/// What the file's bytes say of its digest.
struct DigestCheck {
    enum Status { Match, Mismatch, Absent } status = Absent;
    std::string stored, computed;  ///< hex (stored: as found, when there is one)
};
DigestCheck checkFileDigest(const std::string& path);

}  // namespace xylo
