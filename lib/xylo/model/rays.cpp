// Ray tiles, their hashed contents and the footprint occupancy query.
#include "xylo/model/rays.h"

#include <algorithm>
#include <cmath>

#include "xylo/core/hash.h"
#include "xylo/core/simd.h"
#include "xylo/core/vec.h"
#include "xylo/model/rings.h"

namespace xylo {

namespace {
// Each ray's width and height vary uniformly in [0.6, 1.4] × the mean.
constexpr double kSizeLo = 0.6, kSizeSpan = 0.8, kSizeHi = kSizeLo + kSizeSpan;

/// The angle from a ray to a point, both relative to the gather's centre (each in [−π, π]):
/// their difference as it is when it is within [−π, π] — always, for points narrower than π
/// in θ0 — and wrapped once when not: a block around the pith spans every θ0, and a point near
/// +π is near a ray near −π.
double fromRay(double dPoint, double dRay) {
    const double d = dPoint - dRay;
    return d > kPi ? d - kTwoPi : d < -kPi ? d + kTwoPi : d;
}
}  // namespace

Rays::Rays(const RayParams& p, const Rings& rings, uint64_t seed)
    : mOn(p.densityPerMm2 > 0),
      mWidth(p.widthMm),
      mHeight(p.heightMm),
      mLengthYears(p.lengthYears),
      mTileY(kSizeHi * p.heightMm),
      // Tiles at least a millimetre around: a footprint then spans two or three of them.
      mArcTileMm(std::max(kSizeHi * p.widthMm, 1.0)),
      mSeed(seed) {
    if (!mOn) return;
    const int rows = static_cast<int>(std::ceil(rings.years() / mLengthYears)) + 1;
    mRows.resize(rows);
    for (int i = 0; i < rows; ++i) {
        const double rho = rings.meanRadius((i + 0.5) * mLengthYears);
        Row& r = mRows[i];
        r.arcs = std::max(1, static_cast<int>(std::floor(kTwoPi * rho / mArcTileMm)));
        // Rays crossing a tangential mm² at any t: centres uniform over a row of length L in t,
        // each spanning L, so λ per tile is the density times the tile's tangential area.
        r.lambda = p.densityPerMm2 * (kTwoPi * rho / r.arcs) * mTileY;
        r.p0 = std::exp(-r.lambda);
    }
}

const Rays::Row* Rays::row(int64_t i) const {
    return i >= 0 && i < static_cast<int64_t>(mRows.size()) ? &mRows[static_cast<size_t>(i)] : nullptr;
}

bool Rays::gather(double tLo, double tHi, double thetaMid, double thetaHalf, double yLo, double yHi,
                  double minMeanRadius, std::vector<Ray>& out) const {
    if (!mOn) return false;
    const double halfL = 0.5 * mLengthYears;
    const double rBar = std::max(minMeanRadius, 1e-9);
    const double maxHalfW = 0.5 * kSizeHi * mWidth, maxHalfH = 0.5 * kSizeHi * mHeight;
    // A point lies within thetaHalf of thetaMid and a kept ray within halfW / R̄ + thetaHalf:
    // they are at most that sum apart (with a margin far above rounding).
    const bool wraps = 2 * thetaHalf + maxHalfW / rBar >= kPi * (1 - 1e-9);
    const int64_t i0 = floorToInt(((tLo - halfL) / mLengthYears));
    const int64_t i1 = floorToInt(((tHi + halfL) / mLengthYears));
    const int64_t k0 = floorToInt(((yLo - maxHalfH) / mTileY));
    const int64_t k1 = floorToInt(((yHi + maxHalfH) / mTileY));
    const double theta = wrapTwoPi(thetaMid);
    for (int64_t i = i0; i <= i1; ++i) {
        const Row* r = row(i);
        if (!r) continue;
        const double tileAngle = kTwoPi / r->arcs;
        const double angReach = maxHalfW / rBar + thetaHalf;
        const bool all = angReach >= kPi;
        const int64_t span = all ? r->arcs : static_cast<int64_t>(std::ceil(angReach / tileAngle)) + 1;
        const int64_t aMid = floorToInt((theta / tileAngle));
        const bool wrapAll = all || span * 2 + 1 >= r->arcs;
        const int64_t aLo = wrapAll ? 0 : aMid - span;
        const int64_t aHi = wrapAll ? r->arcs - 1 : aMid + span;
        const uint64_t hRow = hashPrefix(mSeed, Stream::Ray, i);
        for (int64_t a = aLo; a <= aHi; ++a) {
            const int64_t arc = ((a % r->arcs) + r->arcs) % r->arcs;
            const uint64_t hArc = hashCombine(hRow, arc);
            for (int64_t k = k0; k <= k1; ++k) {
                const uint64_t h = hashCombine(hArc, k);
                // Poisson by inversion with the row's e^{−λ}; most tiles are empty.
                const double u = toUnit(h);
                if (u <= r->p0) continue;
                double p = r->p0, cdf = p;
                int m = 0;
                while (u > cdf && m < 64) {
                    ++m;
                    p *= r->lambda / m;
                    cdf += p;
                }
                for (int q = 0; q < m; ++q) {
                    const uint64_t hq = hashNext(h, static_cast<uint64_t>(q) + 1);
                    Ray c;
                    c.tc = (static_cast<double>(i) + toUnit(hashNext(hq, 1))) * mLengthYears;
                    c.halfL = halfL;
                    if (c.tc + halfL < tLo || c.tc - halfL > tHi) continue;
                    const uint64_t hs = hashNext(hq, 4);
                    c.halfH = 0.5 * mHeight * (kSizeLo + kSizeSpan * toUnit(hashNext(hs, 1)));
                    c.yc = (static_cast<double>(k) + toUnit(hashNext(hq, 3))) * mTileY;
                    if (c.yc + c.halfH < yLo || c.yc - c.halfH > yHi) continue;
                    c.halfW = 0.5 * mWidth * (kSizeLo + kSizeSpan * toUnit(hs));
                    c.thetaC = (static_cast<double>(arc) + toUnit(hashNext(hq, 2))) * tileAngle;
                    c.dTheta = wrapPi(c.thetaC - theta);
                    if (std::fabs(c.dTheta) > c.halfW / rBar + thetaHalf) continue;
                    c.invHalfW = 1.0 / c.halfW;
                    c.invHalfH = 1.0 / c.halfH;
                    c.tSpan = 1 + std::fabs(c.tc) + c.halfL;
                    c.ySpan = 1 + std::fabs(c.yc) + c.halfH;
                    out.push_back(c);
                }
            }
        }
    }
    return wraps;
}

void Rays::select(const std::vector<Ray>& list, bool wraps, double tLo, double tHi, double dLo, double dHi,
                  double yLo, double yHi, double minMeanRadius, std::vector<Ray>& out) {
    // occupancy() keeps a ray for a point when |t − tc| <= halfL + reach.dt, |y − yc| <= halfH +
    // reach.dy and |R̄·d| <= halfW + R̄·reach.dθ, and a subsample it hits lies inside those too;
    // the caller's box holds every point widened by its reach. Each bound here is widened by a
    // relative 1e-7 besides, far above those tests' rounding, so no ray any of them keeps is lost.
    constexpr double kMargin = 1e-7;
    // The angular half-width halfW / R̄ by a product: it is rounded either way, and the margin
    // covers far more than an ulp.
    const double invRBar = 1.0 / std::max(minMeanRadius, 1e-9);
    const double tAbs = std::fabs(tLo), tAbs2 = std::fabs(tHi), yAbs = std::fabs(yLo), yAbs2 = std::fabs(yHi);
    for (const Ray& k : list) {
        const double mt = kMargin * (k.tSpan + tAbs + tAbs2);
        if (k.tc + k.halfL < tLo - mt || k.tc - k.halfL > tHi + mt) continue;
        const double my = kMargin * (k.ySpan + yAbs + yAbs2);
        if (k.yc + k.halfH < yLo - my || k.yc - k.halfH > yHi + my) continue;
        const double w = k.halfW * invRBar;
        const double md = kMargin * (1 + std::fabs(k.dTheta) + w + std::fabs(dLo) + std::fabs(dHi));
        // The ray where it is, or (a list about the pith, where occupancy() wraps) a turn away.
        auto misses = [&](double d) { return d + w < dLo - md || d - w > dHi + md; };
        if (misses(k.dTheta) && (!wraps || (misses(k.dTheta - kTwoPi) && misses(k.dTheta + kTwoPi)))) continue;
        out.push_back(k);
    }
}

double Rays::occupancy(const Ray* list, int count, bool wraps, double t, double dTheta0, double y, double rBar,
                       const double axisT[3], const double axisTheta[3], const double axisY[3],
                       const SubsamplePattern& pattern, const Reach& reach) {
    const int n = pattern.n;
    if (count == 0) return 0.0;
    rBar = std::max(rBar, 1e-9);
    // Keep the rays some subsample can reach. Angles are relative to the gather's centre.
    constexpr int kMax = 64;
    struct Near {
        const Ray* ray;
        double dThetaFromCentre;  ///< θ0 − θc at the point
    };
    Near near[kMax];
    int m = 0;
    bool overflow = false;
    auto collect = [&](auto difference) {
        for (int c = 0; c < count; ++c) {
            const Ray& k = list[c];
            if (std::fabs(t - k.tc) > k.halfL + reach.dt) continue;
            if (std::fabs(y - k.yc) > k.halfH + reach.dy) continue;
            const double d = difference(k);
            if (std::fabs(rBar * d) > k.halfW + rBar * reach.dTheta) continue;
            if (m < kMax) near[m++] = {&k, d};
            else overflow = true;
        }
    };
    if (wraps) collect([&](const Ray& k) { return fromRay(dTheta0, k.dTheta); });
    else collect([&](const Ray& k) { return dTheta0 - k.dTheta; });
    if (m == 0) return 0.0;
    auto inside = [&](const Ray& k, double d, double ts, double ys) {
        if (std::fabs(ts - k.tc) > k.halfL) return false;
        const double ds = rBar * d * k.invHalfW;
        const double dy = (ys - k.yc) * k.invHalfH;
        return ds * ds + dy * dy <= 1.0;
    };
    if (n == 0) {
        if (!overflow) {
            for (int c = 0; c < m; ++c)
                if (inside(*near[c].ray, near[c].dThetaFromCentre, t, y)) return 1.0;
            return 0.0;
        }
        for (int c = 0; c < count; ++c)
            if (inside(list[c], fromRay(dTheta0, list[c].dTheta), t, y)) return 1.0;
        return 0.0;
    }
    // The subsamples' offsets in (t, θ0, y), then one branch-free pass per near ray, two
    // samples at a time.
    alignas(16) double ot[kMaxSubsamples], oth[kMaxSubsamples], oy[kMaxSubsamples];
    projectSubsamples(pattern, axisT, ot);
    projectSubsamples(pattern, axisTheta, oth);
    projectSubsamples(pattern, axisY, oy);
    uint64_t hit[4] = {0, 0, 0, 0};
    const simd::D2 one = simd::splat(1.0);
    auto mark = [&](const Ray& k, double d) {
        const simd::D2 dt = simd::splat(t - k.tc), dd = simd::splat(d), dy = simd::splat(y - k.yc);
        const simd::D2 sw = simd::splat(rBar * k.invHalfW), sh = simd::splat(k.invHalfH), hl = simd::splat(k.halfL);
        for (int s = 0; s < n; s += 2) {
            const simd::D2 ds = simd::mul(simd::add(dd, simd::load(oth + s)), sw);
            const simd::D2 dh = simd::mul(simd::add(dy, simd::load(oy + s)), sh);
            const unsigned inT = simd::lessEqualMask(simd::absv(simd::add(dt, simd::load(ot + s))), hl);
            const unsigned inL = simd::lessEqualMask(simd::add(simd::mul(ds, ds), simd::mul(dh, dh)), one);
            hit[s >> 6] |= static_cast<uint64_t>(inT & inL) << (s & 63);
        }
    };
    if (!overflow) {
        for (int c = 0; c < m; ++c) mark(*near[c].ray, near[c].dThetaFromCentre);
    } else {
        // More near rays than the short list holds: test the whole list (the answer is the same).
        for (int c = 0; c < count; ++c) mark(list[c], fromRay(dTheta0, list[c].dTheta));
    }
    if (n & 1) hit[n >> 6] &= ~(uint64_t(1) << (n & 63));  // the padding sample
    int hits = 0;
    for (int w = 0; w <= (n - 1) >> 6; ++w) hits += popcount64(hit[w]);
    return static_cast<double>(hits) / n;
}

}  // namespace xylo
