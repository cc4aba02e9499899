// Vessel generation (diffuse tiles, ring-porous rows), the (t, θ) look-up index and the
// footprint occupancy query.
#include "xylo/model/vessels.h"

#include <algorithm>
#include <cmath>

#include "xylo/core/error.h"
#include "xylo/core/hash.h"
#include "xylo/core/simd.h"
#include "xylo/model/random.h"
#include "xylo/model/rings.h"

namespace xylo {

namespace {
constexpr uint64_t kMaxVessels = 200u << 20;

/// 4·sin²(x/2) = 2(1 − cos x): the series to x⁶ below |x| = 1 (error < 5e-5·x²), exact above.
inline double chordFactor(double x) {
    const double x2 = x * x;
    if (x2 < 1.0) return x2 * (1.0 - x2 * (1.0 / 12.0 - x2 * (1.0 / 360.0)));
    return 2.0 * (1.0 - std::cos(x));
}

/// R − Rc at (t, θ) = (tc + dt, θc + dθ), from the jet at the centre (second order).
inline double radiusChange(const Vessels::Vessel& v, double dt, double dTheta) {
    return dt * (v.rt + 0.5 * v.rtt * dt + v.rtth * dTheta) + dTheta * (v.rth + 0.5 * v.rthth * dTheta);
}

/// |p − c|² on the end face: (R − Rc)² + 4·R·Rc·sin²(Δθ/2).
inline double distance2(const Vessels::Vessel& v, double dt, double dTheta) {
    const double dR = radiusChange(v, dt, dTheta);
    return dR * dR + (v.r + dR) * v.r * chordFactor(dTheta);
}
}  // namespace

int64_t Vessels::ringCount(double perMm, double meanRadiusMm) { return std::llround(perMm * kTwoPi * meanRadiusMm); }

Vec2d Vessels::Vessel::centre() const { return {r * std::cos(theta), r * std::sin(theta)}; }

double Vessels::tileSize(const VesselParams& p) {
    // At least the largest diameter; for sparse vessels larger, so that a tile holds about two.
    const double maxMean = p.kind == VesselKind::SemiRing ? std::max(p.radiusMm, p.latewoodRadiusMm) : p.radiusMm;
    double h = 2.0 * (maxMean + 4.0 * p.radiusSdMm);
    const double density = std::max(p.densityPerMm2, p.latewoodDensityPerMm2);
    if (density > 0) h = std::max(h, std::sqrt(2.0 / density));
    if (p.perMm > 0) h = std::max(h, 1.0 / p.perMm);
    return std::max(h, 1e-4);
}

void Vessels::add(const Rings& rings, double t, double theta, double radius) {
    const Rings::Jet j = rings.jet(t, theta);
    Vessel v;
    v.t = t;
    v.theta = theta;
    v.radius = static_cast<float>(radius);
    v.r = static_cast<float>(j.r);
    v.rt = static_cast<float>(j.rt);
    v.rth = static_cast<float>(j.rth);
    v.rtt = static_cast<float>(j.rtt);
    v.rtth = static_cast<float>(j.rtth);
    v.rthth = static_cast<float>(j.rthth);
    // The disc's extent in (t, θ): to first order it is (R_t dt + R_θ dθ)² + (R dθ)² <= r², so
    // |dt| <= r·sqrt(1 + (R_θ/R)²)/R_t and |dθ| <= r/R; 25 % more covers the second order
    // (a vessel is far smaller than a ring or the radius). Near the pith it spans all angles.
    v.tExtent = static_cast<float>(1.25 * radius * std::sqrt(1 + (j.rth / j.r) * (j.rth / j.r)) / j.rt);
    v.thetaExtent = static_cast<float>(radius < 0.5 * j.r ? 1.25 * radius / j.r : kPi);
    mVessels.push_back(v);
    if (mVessels.size() > kMaxVessels)
        throw InputError("vessels: over 200 M vessels in the annulus; reduce the region, the log or "
                         "vessels.density_per_mm2");
}

Vessels::Vessels(const VesselParams& p, const Rings& rings, std::pair<double, double> ageRange, uint64_t seed,
                 double footprintMm)
    : mKind(p.kind) {
    if (mKind == VesselKind::None) return;
    auto [tLo, tHi] = ageRange;
    const bool semi = mKind == VesselKind::SemiRing;
    const double maxMean = semi ? std::max(p.radiusMm, p.latewoodRadiusMm) : p.radiusMm;
    mMaxRadius = maxMean + 4.0 * p.radiusSdMm;
    // The generation tiles are fixed by the model; look-up buckets may be coarser for large
    // footprints (a bucket is a whole number of tiles, so every vessel lands in one bucket).
    const double genTile = tileSize(p);

    tLo = std::clamp(tLo, 0.0, static_cast<double>(rings.years()));
    tHi = std::clamp(tHi, tLo, static_cast<double>(rings.years()));
    const double b = rings.angularBound();
    const double rIn = std::max(0.0, (1 - b) * rings.meanRadius(tLo) - mMaxRadius);
    const double rOut = (1 + b) * rings.meanRadius(tHi) + mMaxRadius;
    const double eps = 1e-9;
    const double tKeepLo = tLo - 1.0, tKeepHi = tHi + 1.0;  // keep what the annulus's queries can reach
    auto truncatedRadius = [&](uint64_t h, double mean) {
        return truncatedNormal(h, mean, p.radiusSdMm, std::max(0.0, mean - 4 * p.radiusSdMm), mean + 4 * p.radiusSdMm);
    };

    // Diffuse vessels (diffuse-porous, and the diffuse part of semi-ring-porous wood).
    if (mKind == VesselKind::Diffuse || semi) {
        const double densityMax = semi ? std::max(p.densityPerMm2, p.latewoodDensityPerMm2) : p.densityPerMm2;
        const double lambda = densityMax * genTile * genTile;
        const int64_t genLo = static_cast<int64_t>(std::floor(-rOut / genTile)) - 1;
        const int64_t genHi = static_cast<int64_t>(std::ceil(rOut / genTile)) + 1;
        for (int64_t iz = genLo; iz <= genHi; ++iz) {
            for (int64_t ix = genLo; ix <= genHi; ++ix) {
                // Skip tiles that lie wholly outside the annulus.
                const double x0 = ix * genTile, z0 = iz * genTile, x1 = x0 + genTile, z1 = z0 + genTile;
                const double nx = std::clamp(0.0, x0, x1), nz = std::clamp(0.0, z0, z1);
                const double near = std::hypot(nx, nz);
                const double far = std::hypot(std::max(std::fabs(x0), std::fabs(x1)),
                                              std::max(std::fabs(z0), std::fabs(z1)));
                if (near > rOut + eps || far < rIn - eps) continue;
                const uint64_t h = hashCell(seed, Stream::VesselTile, ix, iz);
                const int64_t n = poisson(h, lambda);
                for (int64_t k = 0; k < n; ++k) {
                    const uint64_t hk = hashNext(h, static_cast<uint64_t>(k) + 1);
                    const double cx = (ix + toUnit(hashNext(hk, 1))) * genTile;
                    const double cz = (iz + toUnit(hashNext(hk, 2))) * genTile;
                    double mean = p.radiusMm;
                    // Its end-face coordinates: growth time and angle of the centre.
                    const double theta = wrapTwoPi(std::atan2(cz, cx));
                    const double t = rings.growthTime(std::hypot(cx, cz), rings.angle(theta));
                    if (t > rings.years() || t < tKeepLo || t > tKeepHi) continue;
                    if (semi) {
                        // Density and radius fall across the year (thinning of the densest process).
                        const double f = t - std::floor(t);
                        const double density = p.densityPerMm2 + (p.latewoodDensityPerMm2 - p.densityPerMm2) * f;
                        if (toUnit(hashNext(hk, 3)) * densityMax >= density) continue;
                        mean = p.radiusMm + (p.latewoodRadiusMm - p.radiusMm) * f;
                    }
                    const double radius = truncatedRadius(hashNext(hk, 4), mean);
                    if (radius <= 0) continue;
                    add(rings, t, theta, radius);
                }
            }
        }
    }

    // Ring-porous rows along each ring boundary t = j (§5.4; P per mm of circumference).
    if (mKind == VesselKind::Ring || semi) {
        const int jLo = std::max(1, static_cast<int>(std::floor(tLo)) - 1);
        const int jHi = std::min(rings.years() - 1, static_cast<int>(std::ceil(tHi)) + 1);
        for (int j = jLo; j <= jHi; ++j) {
            const int64_t n = ringCount(p.perMm, rings.meanRadius(j));
            for (int64_t k = 0; k < n; ++k) {
                const uint64_t h = hashCell(seed, Stream::VesselRing, j, k);
                const double phi = wrapTwoPi(kTwoPi * (k + p.jitter * toSigned(hashNext(h, 1))) / n);
                const double t = j + p.band * toUnit(hashNext(h, 2));
                const double radius = truncatedRadius(hashNext(h, 3), p.radiusMm);
                if (radius <= 0 || t < tKeepLo || t > tKeepHi) continue;
                add(rings, t, phi, radius);
            }
        }
    }

    buildIndex(rings, footprintMm);
}

void Vessels::buildIndex(const Rings& rings, double footprintMm) {
    // Rows of growth time about a bucket (mm) high, split into bins about a bucket wide; the
    // bucket grows with the footprint so that a query visits few of them. Each vessel is entered
    // in every bucket its (t, θ) extent touches, so a point needs only the bucket it lies in.
    if (mVessels.empty()) return;
    const double bucket = std::max(2.0 * mMaxRadius, 2.0 * footprintMm);
    double tMin = 1e300, tMax = -1e300;
    for (const Vessel& v : mVessels) {
        tMin = std::min(tMin, v.t - v.tExtent);
        tMax = std::max(tMax, v.t + v.tExtent);
    }
    const double meanWidth = rings.meanRadius(rings.years()) / rings.years();
    mRowYears = std::max(bucket / meanWidth, 1e-6);
    mInvRowYears = 1.0 / mRowYears;
    mRowLo = floorToInt(tMin * mInvRowYears);
    mRows = floorToInt(tMax * mInvRowYears) - mRowLo + 1;
    mRowBins.resize(mRows);
    mRowFirstBin.assign(mRows + 1, 0);
    for (int64_t i = 0; i < mRows; ++i) {
        const double mid = rings.meanRadius(std::max(0.0, (mRowLo + i + 0.5) * mRowYears));
        mRowBins[i] = static_cast<int32_t>(std::clamp(std::floor(kTwoPi * mid / bucket), 1.0, 1e6));
        mRowFirstBin[i + 1] = mRowFirstBin[i] + mRowBins[i];
    }
    // Visits every bucket a vessel's extent touches (two passes: count, then fill).
    auto forEachBin = [&](const Vessel& v, auto&& f) {
        const int64_t r0 = floorToInt((v.t - v.tExtent) * mInvRowYears) - mRowLo;
        const int64_t r1 = floorToInt((v.t + v.tExtent) * mInvRowYears) - mRowLo;
        for (int64_t row = r0; row <= r1; ++row) {
            const int32_t n = mRowBins[row];
            int64_t k0 = 0, k1 = n - 1;
            if (v.thetaExtent < kPi && 2 * v.thetaExtent * kInvTwoPi * n + 2 < n) {
                k0 = floorToInt((v.theta - v.thetaExtent) * kInvTwoPi * n);
                k1 = floorToInt((v.theta + v.thetaExtent) * kInvTwoPi * n);
            }
            for (int64_t kk = k0; kk <= k1; ++kk) {
                const int64_t k = ((kk % n) + n) % n;
                f(mRowFirstBin[row] + static_cast<uint32_t>(k));
            }
        }
    };
    mBinStart.assign(mRowFirstBin[mRows] + 1, 0);
    for (const Vessel& v : mVessels) forEachBin(v, [&](uint32_t bin) { ++mBinStart[bin + 1]; });
    for (size_t i = 1; i < mBinStart.size(); ++i) mBinStart[i] += mBinStart[i - 1];
    mOrder.resize(mBinStart.back());
    std::vector<uint32_t> fill(mBinStart.begin(), mBinStart.end() - 1);
    for (uint32_t i = 0; i < mVessels.size(); ++i)
        forEachBin(mVessels[i], [&](uint32_t bin) { mOrder[fill[bin]++] = i; });
}

size_t Vessels::memoryBytes() const {
    return mVessels.size() * (sizeof(Vessel) + sizeof(uint32_t)) + mBinStart.size() * sizeof(uint32_t) +
           mRowBins.size() * (sizeof(int32_t) + sizeof(uint32_t) + sizeof(double));
}

double Vessels::estimateBytes(const VesselParams& p, const Rings& rings, double tLo, double tHi) {
    if (p.kind == VesselKind::None) return 0;
    const double density = std::max(p.densityPerMm2, p.latewoodDensityPerMm2);
    const double b = rings.angularBound();
    const double rOut = (1 + b) * rings.meanRadius(std::min<double>(tHi + 1, rings.years()));
    const double rIn = std::max(0.0, (1 - b) * rings.meanRadius(std::max(0.0, tLo - 1)));
    double vessels = 0;
    if (p.kind == VesselKind::Diffuse || p.kind == VesselKind::SemiRing)
        vessels += density * kPi * (rOut * rOut - rIn * rIn);
    if (p.kind == VesselKind::Ring || p.kind == VesselKind::SemiRing)
        vessels += p.perMm * kTwoPi * (rOut + rIn) * 0.5 * std::max(1.0, tHi - tLo + 2);
    // Vessels, their index, and the vector's growth headroom while generating.
    return vessels * (2.0 * sizeof(Vessel) + 2 * sizeof(uint32_t));
}

template <class F>
bool Vessels::forEachInBuckets(int64_t r0, int64_t r1, double theta, double thetaHalf, F&& f) const {
    r0 = std::max<int64_t>(0, r0);
    r1 = std::min<int64_t>(mRows - 1, r1);
    for (int64_t row = r0; row <= r1; ++row) {
        const int32_t bins = mRowBins[row];
        int64_t k0 = 0, k1 = bins - 1;
        if (2 * thetaHalf * kInvTwoPi * bins + 2 < bins) {
            k0 = floorToInt((theta - thetaHalf) * kInvTwoPi * bins);
            k1 = floorToInt((theta + thetaHalf) * kInvTwoPi * bins);
        }
        for (int64_t kk = k0; kk <= k1; ++kk) {
            const int64_t k = kk < 0 ? kk + bins : (kk >= bins ? kk - bins : kk);
            const uint32_t bin = mRowFirstBin[row] + static_cast<uint32_t>(k);
            for (uint32_t i = mBinStart[bin], e = mBinStart[bin + 1]; i < e; ++i)
                if (f(mOrder[i])) return true;
        }
    }
    return false;
}

template <class F>
bool Vessels::forEachInWindow(double tLo, double tHi, double thetaMid, double thetaHalf, F&& f) const {
    if (mVessels.empty()) return false;
    // A query's own gross tests (occupancy() below) pass only for a vessel within its reach plus
    // the vessel's extent; the window contains every query's reach, so a vessel that fails this
    // test fails theirs. The margin absorbs the rounding of the queries' own sums. Such a vessel's
    // extent overlaps the window widened by the margin, by the margin at least, so the buckets
    // it was entered in (floors of its extent's ends) meet the widened window's.
    const double margin = 1e-9 * (1.0 + std::fabs(tHi) + thetaHalf);
    const double theta = (thetaMid >= 0 && thetaMid < kTwoPi) ? thetaMid : wrapTwoPi(thetaMid);
    return forEachInBuckets(floorToInt((tLo - margin) * mInvRowYears) - mRowLo,
                            floorToInt((tHi + margin) * mInvRowYears) - mRowLo, theta, thetaHalf + margin,
                            [&](uint32_t index) {
                                const Vessel& v = mVessels[index];
                                if (v.t + v.tExtent < tLo - margin || v.t - v.tExtent > tHi + margin) return false;
                                if (std::fabs(wrapPi(theta - v.theta)) > thetaHalf + v.thetaExtent + margin)
                                    return false;
                                return f(index);
                            });
}

bool Vessels::mayReach(double tLo, double tHi, double thetaMid, double thetaHalf) const {
    return forEachInWindow(tLo, tHi, thetaMid, thetaHalf, [](uint32_t) { return true; });
}

void Vessels::near(double tLo, double tHi, double thetaMid, double thetaHalf, std::vector<uint32_t>& out) const {
    out.clear();
    forEachInWindow(tLo, tHi, thetaMid, thetaHalf, [&](uint32_t index) {
        // A vessel spanning two buckets is met twice; the lists are short.
        if (std::find(out.begin(), out.end(), index) == out.end()) out.push_back(index);
        return false;
    });
}

double Vessels::occupancy(double t, double theta0, const double axisT[3], const double axisTheta[3],
                          const SubsamplePattern& pattern) const {
    if (mVessels.empty()) return 0.0;
    double reachT = 0, reachTheta = 0;
    for (int k = 0; k < 3; ++k) {
        reachT += std::fabs(axisT[k]);
        reachTheta += std::fabs(axisTheta[k]);
    }
    const int64_t r0 = floorToInt((t - reachT) * mInvRowYears) - mRowLo;
    const int64_t r1 = floorToInt((t + reachT) * mInvRowYears) - mRowLo;
    const double theta = (theta0 >= 0 && theta0 < kTwoPi) ? theta0 : wrapTwoPi(theta0);
    // The query's own buckets; past the short list of candidates, every vessel of their rows.
    return occupancyOf(
        [&](auto&& f) { forEachInBuckets(r0, r1, theta, reachTheta, f); },
        [&](auto&& f) {
            for (int64_t row = std::max<int64_t>(0, r0); row <= std::min<int64_t>(mRows - 1, r1); ++row) {
                const uint32_t first = mRowFirstBin[row];
                for (uint32_t i = mBinStart[first], e = mBinStart[first + mRowBins[row]]; i < e; ++i) f(mOrder[i]);
            }
        },
        t, theta, reachT, reachTheta, axisT,
        axisTheta, pattern);
}

double Vessels::occupancy(const uint32_t* candidates, int count, double t, double theta0, const double axisT[3],
                          const double axisTheta[3], double reachT, double reachTheta,
                          const SubsamplePattern& pattern) const {
    if (count == 0) return 0.0;
    const double theta = (theta0 >= 0 && theta0 < kTwoPi) ? theta0 : wrapTwoPi(theta0);
    auto visit = [&](auto&& f) {
        for (int i = 0; i < count; ++i)
            if (f(candidates[i])) return;
    };
    return occupancyOf(visit, visit, t, theta, reachT, reachTheta, axisT, axisTheta, pattern);
}

template <class Visit, class VisitAll>
double Vessels::occupancyOf(Visit&& visit, VisitAll&& visitAll, double t, double theta, double reachT,
                            double reachTheta, const double axisT[3], const double axisTheta[3],
                            const SubsamplePattern& pattern) const {
    const int n = pattern.n;
    struct Candidate {
        const Vessel* v;
        double dt, dTheta;
        bool wide;  ///< the footprint spans near a radian of angle (at the pith): exact chords
    };
    constexpr int kMaxCandidates = 48;
    Candidate cand[kMaxCandidates];
    int count = 0;
    bool overflow = false, full = false;
    visit([&](uint32_t index) {
        const Vessel& v = mVessels[index];
        const double dt = t - v.t;
        if (std::fabs(dt) > reachT + v.tExtent) return false;
        const double dTheta = wrapPi(theta - v.theta);
        if (std::fabs(dTheta) > reachTheta + v.thetaExtent) return false;
        // The centre's end-face distance, and how far the footprint's subsamples reach (radial
        // and tangential parts of each half-axis, a conservative bound; 5 % more for the
        // second-order terms over the footprint).
        const double d2 = distance2(v, dt, dTheta);
        // Σ_k |R_t aT_k + R_θ aθ_k| + |R aθ_k| <= |R_t|·Σ|aT| + (|R_θ| + R)·Σ|aθ|.
        const double reach = 1.05 * (std::fabs(v.rt) * reachT + (std::fabs(v.rth) + v.r) * reachTheta) + 1e-9;
        const double outer = v.radius + reach;
        if (d2 >= outer * outer) return false;
        const double inner = v.radius - reach;
        if (inner > 0 && d2 < inner * inner) return full = true;  // the whole footprint is inside
        if (n == 0) {
            if (d2 < static_cast<double>(v.radius) * v.radius) return full = true;
            return false;
        }
        bool listed = false;  // a vessel spanning two buckets is met twice
        for (int c = 0; c < count && !listed; ++c) listed = cand[c].v == &v;
        if (listed) return false;
        if (count < kMaxCandidates) cand[count++] = {&v, dt, dTheta, std::fabs(dTheta) + reachTheta > 0.9};
        else overflow = true;
        return false;
    });
    if (full) return 1.0;
    if (n == 0 || count == 0) return 0.0;
    // The subsamples' offsets in (t, θ0), then one branch-free pass per candidate, two at a time.
    alignas(16) double ot[kMaxSubsamples], oth[kMaxSubsamples];
    projectSubsamples(pattern, axisT, ot);
    projectSubsamples(pattern, axisTheta, oth);
    uint64_t hit[4] = {0, 0, 0, 0};
    auto markExact = [&](const Vessel& v, double dt0, double dth0) {
        for (int s = 0; s < n; ++s)
            if (distance2(v, dt0 + ot[s], dth0 + oth[s]) < static_cast<double>(v.radius) * v.radius)
                hit[s >> 6] |= uint64_t(1) << (s & 63);
    };
    for (int c = 0; c < count; ++c) {
        const Vessel& v = *cand[c].v;
        if (cand[c].wide) {
            markExact(v, cand[c].dt, cand[c].dTheta);
            continue;
        }
        const simd::D2 dt0 = simd::splat(cand[c].dt), dth0 = simd::splat(cand[c].dTheta);
        const simd::D2 rt = simd::splat(v.rt), rth = simd::splat(v.rth), rtt = simd::splat(0.5 * v.rtt),
                       rtth = simd::splat(v.rtth), rthth = simd::splat(0.5 * v.rthth), rc = simd::splat(v.r);
        const simd::D2 r2 = simd::splat(static_cast<double>(v.radius) * v.radius);
        const simd::D2 c12 = simd::splat(1.0 / 12.0), c360 = simd::splat(1.0 / 360.0), one = simd::splat(1.0);
        // distance2() two subsamples at a time (the chord by its series: the footprint spans
        // under a radian here).
        for (int s = 0; s < n; s += 2) {
            const simd::D2 dt = simd::add(dt0, simd::load(ot + s)), dth = simd::add(dth0, simd::load(oth + s));
            const simd::D2 dR = simd::add(
                simd::mul(dt, simd::add(rt, simd::add(simd::mul(rtt, dt), simd::mul(rtth, dth)))),
                simd::mul(dth, simd::add(rth, simd::mul(rthth, dth))));
            const simd::D2 x2 = simd::mul(dth, dth);
            // The series of 4 sin²(x/2): within 5e-5 relative below a radian ('wide' ones go exact).
            const simd::D2 chord = simd::mul(x2, simd::sub(one, simd::mul(x2, simd::sub(c12, simd::mul(x2, c360)))));
            const simd::D2 d2 = simd::add(simd::mul(dR, dR), simd::mul(simd::mul(simd::add(rc, dR), rc), chord));
            hit[s >> 6] |= static_cast<uint64_t>(simd::lessMask(d2, r2)) << (s & 63);
        }
    }
    if (overflow) {
        // More candidates than the short list holds: the rest, one subsample at a time (rare).
        visitAll([&](uint32_t index) {
            const Vessel& v = mVessels[index];
            bool listed = false;
            for (int c = 0; c < count && !listed; ++c) listed = cand[c].v == &v;
            if (!listed) markExact(v, t - v.t, wrapPi(theta - v.theta));  // repeats are harmless
            return false;
        });
    }
    if (n & 1) hit[n >> 6] &= ~(uint64_t(1) << (n & 63));  // the padding sample
    int hits = 0;
    for (int w = 0; w <= (n - 1) >> 6; ++w) hits += popcount64(hit[w]);
    return static_cast<double>(hits) / n;
}

}  // namespace xylo
