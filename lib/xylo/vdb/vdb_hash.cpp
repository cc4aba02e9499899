// Content hashes of grids and files (XXH3-128 over a fixed serialisation) and the file digest
// patched into a written file's placeholder.
#include "xylo/vdb/vdb_hash.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <sstream>
#include <type_traits>
#include <vector>

#include <fcntl.h>
#include <unistd.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <xxhash.h>

#include "xylo/core/error.h"

namespace xylo {

namespace {

/// An XXH3-128 stream.
class Hasher {
public:
    Hasher() : mState(XXH3_createState()) {
        if (!mState) throw std::bad_alloc();
        XXH3_128bits_reset(mState);
    }
    ~Hasher() { XXH3_freeState(mState); }
    Hasher(const Hasher&) = delete;
    Hasher& operator=(const Hasher&) = delete;

    void bytes(const void* p, size_t n) { XXH3_128bits_update(mState, p, n); }
    template <typename T>
    void value(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        bytes(&v, sizeof v);
    }
    /// Length-prefixed, so that ("ab", "c") and ("a", "bc") differ.
    void text(const std::string& s) {
        value(static_cast<uint64_t>(s.size()));
        bytes(s.data(), s.size());
    }
    Hash128 digest() const {
        const XXH128_hash_t h = XXH3_128bits_digest(mState);
        return {h.high64, h.low64};
    }

private:
    XXH3_state_t* mState;
};

/// The value as the file holds it: floating-point components rounded to half when the grid
/// is saved as half floats (OpenVDB's own conversion), and as they are otherwise.
template <typename T>
T asSaved(const T& v, bool half) {
    if constexpr (std::is_floating_point_v<T>) {
        return half ? static_cast<T>(static_cast<float>(openvdb::math::half(static_cast<float>(v)))) : v;
    } else if constexpr (openvdb::VecTraits<T>::IsVec) {
        if constexpr (std::is_floating_point_v<typename openvdb::VecTraits<T>::ElementType>) {
            T out = v;
            for (int i = 0; i < openvdb::VecTraits<T>::Size; ++i) out[i] = asSaved(v[i], half);
            return out;
        } else {
            return v;
        }
    } else {
        return v;
    }
}

template <typename T>
void hashValue(Hasher& h, const T& v, bool half) {
    if constexpr (std::is_same_v<T, bool> || std::is_same_v<T, openvdb::ValueMask>) {
        h.value(static_cast<uint8_t>(static_cast<bool>(v)));
    } else {
        h.value(asSaved(v, half));
    }
}

template <typename MaskT>
void hashMask(Hasher& h, const MaskT& mask) {
    for (openvdb::Index i = 0; i < MaskT::WORD_COUNT; ++i) h.value(mask.template getWord<typename MaskT::Word>(i));
}

/// The leaf's values as saved, hashed alone (XXH3-128 in one shot).
template <typename LeafT>
Hash128 leafValuesHash(const LeafT& leaf, bool half) {
    using V = typename LeafT::ValueType;
    XXH128_hash_t h;
    if constexpr (!std::is_same_v<V, bool> && !std::is_same_v<V, openvdb::ValueMask>) {
        if (!half) {  // the values as they are: the buffer itself
            h = XXH3_128bits(leaf.buffer().data(), sizeof(V) * LeafT::SIZE);
            return {h.high64, h.low64};
        }
    }
    if constexpr (std::is_same_v<V, bool> || std::is_same_v<V, openvdb::ValueMask>) {
        uint8_t bytes[LeafT::SIZE];
        for (openvdb::Index i = 0; i < LeafT::SIZE; ++i) bytes[i] = leaf.getValue(i) ? 1 : 0;
        h = XXH3_128bits(bytes, sizeof bytes);
    } else {
        V values[LeafT::SIZE];
        for (openvdb::Index i = 0; i < LeafT::SIZE; ++i) values[i] = asSaved(leaf.getValue(i), half);
        h = XXH3_128bits(values, sizeof values);
    }
    return {h.high64, h.low64};
}

/// Internal nodes and each leaf's origin and mask go into `h` in tree order; the leaves, whose
/// values are most of the data, are listed so that their values can be hashed in parallel.
template <typename NodeT, typename LeafT>
void hashNode(Hasher& h, const NodeT& node, bool half, std::vector<const LeafT*>& leaves) {
    h.value(node.origin());
    hashMask(h, node.getValueMask());
    if constexpr (NodeT::LEVEL == 0) {
        leaves.push_back(&node);
    } else {
        hashMask(h, node.getChildMask());
        // The tiles' values, gathered first: one hash update per node, not one per tile (an
        // upper internal node has 32768 entries, nearly all of them tiles).
        using V = typename NodeT::ValueType;
        using Stored = std::conditional_t<std::is_same_v<V, bool> || std::is_same_v<V, openvdb::ValueMask>, uint8_t, V>;
        std::vector<Stored> tiles;
        tiles.reserve(NodeT::NUM_VALUES - node.getChildMask().countOn());
        for (auto it = node.cbeginValueAll(); it; ++it) {
            if constexpr (std::is_same_v<Stored, uint8_t>) tiles.push_back(static_cast<bool>(*it) ? 1 : 0);
            else tiles.push_back(asSaved(*it, half));
        }
        h.bytes(tiles.data(), tiles.size() * sizeof(Stored));
        for (auto it = node.cbeginChildOn(); it; ++it) hashNode(h, *it, half, leaves);
    }
}

template <typename TreeT>
void hashTree(Hasher& h, const TreeT& tree, bool half) {
    using LeafT = typename TreeT::LeafNodeType;
    const auto& root = tree.root();
    hashValue(h, root.background(), half);
    h.value(static_cast<uint64_t>(root.getTableSize()));
    for (auto it = root.cbeginValueAll(); it; ++it) {  // root tiles, in key order
        h.value(it.getCoord());
        h.value(static_cast<uint8_t>(it.isValueOn()));
        hashValue(h, *it, half);
    }
    std::vector<const LeafT*> leaves;
    for (auto it = root.cbeginChildOn(); it; ++it) hashNode(h, *it, half, leaves);
    std::vector<Hash128> values(leaves.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, leaves.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i) values[i] = leafValuesHash(*leaves[i], half);
    });
    h.value(static_cast<uint64_t>(values.size()));
    h.bytes(values.data(), values.size() * sizeof(Hash128));
}

void hashMetadata(Hasher& h, const openvdb::MetaMap& meta, bool (*skip)(const std::string&)) {
    for (auto it = meta.beginMeta(); it != meta.endMeta(); ++it) {
        if (skip(it->first)) continue;
        std::ostringstream value;
        it->second->write(value);  // its byte count, then the value
        h.text(it->first);
        h.text(it->second->typeName());
        h.text(value.str());
    }
}

bool skipGridMeta(const std::string& name) {
    return name == kContentHashKey || name.rfind("file_", 0) == 0;  // OpenVDB adds file_* on writing
}
bool skipFileMeta(const std::string& name) { return name == kContentHashKey || name == kFileDigestKey; }

/// The placeholder's bytes as OpenVDB writes a string metadata item: the name (a 32-bit length,
/// then its characters), the type name likewise, the value's byte count, then the value.
std::string recordPrefix(const std::string& name) {
    std::string s;
    auto length = [&](uint32_t n) { s.append(reinterpret_cast<const char*>(&n), 4); };  // little-endian host
    const std::string type = "string";
    length(static_cast<uint32_t>(name.size()));
    s += name;
    length(static_cast<uint32_t>(type.size()));
    s += type;
    length(32);
    return s;
}
std::string digestRecordPrefix() { return recordPrefix(kFileDigestKey); }
const std::string kPlaceholder(32, '0');

/// The digest of a file's bytes with the 32 at `at` read as '0' (at = npos: none), read in
/// large blocks (faster than mapping it: no page faults).
class FileBytes {
public:
    explicit FileBytes(const std::string& path, int flags = O_RDONLY) : mPath(path) {
        mFd = ::open(path.c_str(), flags);
        if (mFd < 0) throw InputError(path + ": cannot open: " + std::strerror(errno));
        ::posix_fadvise(mFd, 0, 0, POSIX_FADV_SEQUENTIAL);
    }
    ~FileBytes() {
        if (mFd >= 0) ::close(mFd);
    }
    FileBytes(const FileBytes&) = delete;
    FileBytes& operator=(const FileBytes&) = delete;
    int fd() const { return mFd; }

    /// Reads the file once: finds the digest record (its first occurrence) and hashes the bytes
    /// with the digest's 32 read as '0'. Returns the offset of the 32 (npos: no record).
    uint64_t scan(Hash128& digest, std::string& stored) const {
        const std::string prefix = digestRecordPrefix();
        const size_t block = 1u << 20, keep = prefix.size() + 32;
        std::vector<char> buf(block + keep);
        Hasher h;
        uint64_t at = std::string::npos, pos = 0;  // pos: file offset of buf[0]
        size_t have = 0;                               // bytes in buf
        size_t hashed = 0;                             // of them, hashed already
        for (;;) {
            if (have + block > buf.size()) buf.resize(have + block);
            ssize_t n;
            do n = ::read(mFd, buf.data() + have, block);
            while (n < 0 && errno == EINTR);
            if (n < 0) throw InputError(mPath + ": cannot read: " + std::strerror(errno));
            have += static_cast<size_t>(n);
            const bool end = n == 0;
            if (at == std::string::npos) {
                const void* hit = ::memmem(buf.data(), have, prefix.data(), prefix.size());
                if (hit) {
                    const size_t off = static_cast<size_t>(static_cast<const char*>(hit) - buf.data()) + prefix.size();
                    if (off + 32 <= have) {
                        at = pos + off;
                        stored.assign(buf.data() + off, 32);
                        std::memcpy(buf.data() + off, kPlaceholder.data(), 32);
                    } else if (end) {
                        break;  // a record cut off by the file's end is no record
                    } else {
                        continue;  // read on before hashing past the record
                    }
                }
            }
            // Hash all but the last `keep` bytes (a record may start in them), unless at the end.
            const size_t upto = end ? have : (have > keep ? have - keep : 0);
            h.bytes(buf.data() + hashed, upto - hashed);
            hashed = upto;
            if (end) break;
            if (have - hashed < have) {  // move the unhashed tail to the front
                std::memmove(buf.data(), buf.data() + hashed, have - hashed);
                pos += hashed;
                have -= hashed;
                hashed = 0;
            }
        }
        if (at == std::string::npos) return at;
        digest = h.digest();
        return at;
    }

private:
    std::string mPath;
    int mFd = -1;
};

}  // namespace

std::string Hash128::hex() const {
    char buf[33];
    std::snprintf(buf, sizeof buf, "%016llx%016llx", static_cast<unsigned long long>(high),
                  static_cast<unsigned long long>(low));
    return buf;
}

std::optional<Hash128> Hash128::parse(const std::string& hex) {
    if (hex.size() != 32) return std::nullopt;
    for (const char c : hex)
        if (!std::isxdigit(static_cast<unsigned char>(c)) || std::isupper(static_cast<unsigned char>(c))) return std::nullopt;
    return Hash128{std::stoull(hex.substr(0, 16), nullptr, 16), std::stoull(hex.substr(16), nullptr, 16)};
}

std::optional<Hash128> gridContentHash(const openvdb::GridBase& grid) {
    Hasher h;
    h.text(grid.getName());
    h.text(grid.type());
    std::ostringstream transform;
    grid.transform().write(transform);
    h.text(transform.str());
    hashMetadata(h, grid, skipGridMeta);
    const bool half = grid.saveFloatAsHalf();
    const bool known = grid.apply<openvdb::GridTypes>([&](const auto& typed) { hashTree(h, typed.tree(), half); });
    if (!known) return std::nullopt;
    return h.digest();
}

Hash128 fileContentHash(const std::vector<Hash128>& gridHashes, const openvdb::MetaMap& metadata) {
    // In sorted order: readers list a file's grids in their own orders (OpenVDB's io::File by
    // name), and each grid's hash holds its name.
    std::vector<Hash128> sorted = gridHashes;
    std::sort(sorted.begin(), sorted.end(),
              [](const Hash128& a, const Hash128& b) { return a.high != b.high ? a.high < b.high : a.low < b.low; });
    Hasher h;
    h.value(static_cast<uint64_t>(sorted.size()));
    for (const Hash128& g : sorted) h.value(g);
    hashMetadata(h, metadata, skipFileMeta);
    return h.digest();
}

void stampContentHashes(const openvdb::GridPtrVec& grids, openvdb::MetaMap& metadata) {
    std::vector<std::optional<Hash128>> hashes(grids.size());
    tbb::parallel_for(size_t(0), grids.size(), [&](size_t i) { hashes[i] = gridContentHash(*grids[i]); });
    std::vector<Hash128> all;
    for (size_t i = 0; i < grids.size(); ++i) {
        if (!hashes[i]) throw RuntimeError("grid " + grids[i]->getName() + ": type " + grids[i]->type() + " cannot be hashed");
        grids[i]->insertMeta(kContentHashKey, openvdb::StringMetadata(hashes[i]->hex()));
        all.push_back(*hashes[i]);
    }
    metadata.insertMeta(kContentHashKey, openvdb::StringMetadata(fileContentHash(all, metadata).hex()));
    metadata.insertMeta(kFileDigestKey, openvdb::StringMetadata(kPlaceholder));
}

void writeFileDigest(const std::string& path) {
    const FileBytes file(path, O_RDWR);
    Hash128 digest;
    std::string stored;
    const uint64_t at = file.scan(digest, stored);
    if (at == std::string::npos) throw RuntimeError(path + ": the written file has no digest placeholder");
    const std::string hex = digest.hex();
    const ssize_t n = ::pwrite(file.fd(), hex.data(), hex.size(), static_cast<off_t>(at));
    if (n != static_cast<ssize_t>(hex.size())) throw RuntimeError(path + ": cannot write its digest: " + std::strerror(errno));
}

const std::string kContentHashPlaceholder(32, 'f');

void writeFileContentHash(const std::string& path, const Hash128& hash, size_t searchBytes) {
    const FileBytes file(path, O_RDWR);
    std::vector<char> buf(searchBytes);
    size_t have = 0;
    while (have < buf.size()) {
        const ssize_t n = ::read(file.fd(), buf.data() + have, buf.size() - have);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) throw RuntimeError(path + ": cannot read: " + std::strerror(errno));
        if (n == 0) break;
        have += static_cast<size_t>(n);
    }
    const std::string prefix = recordPrefix(kContentHashKey);
    const void* hit = ::memmem(buf.data(), have, prefix.data(), prefix.size());
    const size_t off = hit ? static_cast<size_t>(static_cast<const char*>(hit) - buf.data()) + prefix.size() : 0;
    if (!hit || off + 32 > have || std::string(buf.data() + off, 32) != kContentHashPlaceholder)
        throw RuntimeError(path + ": the written file has no content-hash placeholder");
    const std::string hex = hash.hex();
    if (::pwrite(file.fd(), hex.data(), hex.size(), static_cast<off_t>(off)) != static_cast<ssize_t>(hex.size()))
        throw RuntimeError(path + ": cannot write its content hash: " + std::strerror(errno));
}

DigestCheck checkFileDigest(const std::string& path) {
    const FileBytes file(path);
    DigestCheck out;
    Hash128 digest;
    if (file.scan(digest, out.stored) == std::string::npos) return out;
    out.computed = digest.hex();
    out.status = out.stored == out.computed ? DigestCheck::Match : DigestCheck::Mismatch;
    return out;
}

}  // namespace xylo
