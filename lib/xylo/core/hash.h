// Counter-based hashing: every random draw in xylo is a pure function of (seed, stream, integer cell).
#pragma once

#include <cstdint>

namespace xylo {

/// One stream per kind of draw, so that two features never share random numbers.
enum class Stream : uint64_t {
    RingWidth = 1,
    Fluctuation = 2,
    GrainNoise = 3,
    FiberCell = 4,
    FiberEnd = 5,
    VesselTile = 6,
    VesselRing = 7,
    Ray = 8,
    LicNoise = 9,
    Knot = 10,
};

/// SplitMix64's finaliser: a bijective 64-bit mix with full avalanche.
inline constexpr uint64_t mix64(uint64_t x) {
    x ^= x >> 30;
    x *= 0xbf58476d1ce4e5b9ull;
    x ^= x >> 27;
    x *= 0x94d049bb133111ebull;
    x ^= x >> 31;
    return x;
}

/// Hash of a seed, a stream and up to four signed integer coordinates.
inline constexpr uint64_t hashCell(uint64_t seed, Stream stream, int64_t a, int64_t b = 0, int64_t c = 0,
                                   int64_t d = 0) {
    uint64_t h = mix64(seed + 0x9e3779b97f4a7c15ull * (static_cast<uint64_t>(stream) + 1));
    h = mix64(h ^ (static_cast<uint64_t>(a) + 0x632be59bd9b4e019ull));
    h = mix64(h ^ (static_cast<uint64_t>(b) + 0x8cb92ba72f3d8dd7ull));
    h = mix64(h ^ (static_cast<uint64_t>(c) + 0xd6e8feb86659fd93ull));
    h = mix64(h ^ (static_cast<uint64_t>(d) + 0xa0761d6478bd642full));
    return h;
}

/// Hashing in stages, for nested loops over cells: prefix(seed, stream, a) once per outer cell,
/// then combine(prefix, b) per inner one. One mix per stage.
/// The (seed, stream) part of hashPrefix, for callers that hash many cells of one stream.
inline constexpr uint64_t hashStream(uint64_t seed, Stream stream) {
    return mix64(seed + 0x9e3779b97f4a7c15ull * (static_cast<uint64_t>(stream) + 1));
}
inline constexpr uint64_t hashPrefix(uint64_t streamHash, int64_t a) {
    return mix64(streamHash ^ (static_cast<uint64_t>(a) * 0xd6e8feb86659fd93ull + 0x632be59bd9b4e019ull));
}
inline constexpr uint64_t hashPrefix(uint64_t seed, Stream stream, int64_t a) {
    return hashPrefix(hashStream(seed, stream), a);
}
inline constexpr uint64_t hashCombine(uint64_t h, int64_t b) {
    return mix64(h ^ (static_cast<uint64_t>(b) * 0x8cb92ba72f3d8dd7ull + 0xa0761d6478bd642full));
}

/// The k-th further 64-bit draw from one cell's hash (k = 0, 1, ...).
inline constexpr uint64_t hashNext(uint64_t h, uint64_t k) { return mix64(h + 0x9e3779b97f4a7c15ull * (k + 1)); }

/// Uniform in [0, 1) from the top 53 bits.
inline constexpr double toUnit(uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

/// Uniform in [−1, 1).
inline constexpr double toSigned(uint64_t h) { return 2.0 * toUnit(h) - 1.0; }

}  // namespace xylo
