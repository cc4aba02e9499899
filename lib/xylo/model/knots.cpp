// Branch geometry, life and membership (docs/knots.md), the index over branches, the placement
// of a config's branches and what they make of a point: the knot itself and the flow round it.
#include "xylo/model/knots.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "xylo/core/hash.h"
#include "xylo/core/smooth.h"
#include "xylo/model/random.h"

namespace xylo {

Branch::Branch(const BranchParams& p, double reachRadius) : mP(p) {
    for (const double v : {p.y0, p.theta0, p.d, p.e, p.g, p.radiusRate, p.t0, p.tDeath, p.tOver, p.rEnd})
        if (!std::isfinite(v)) throw std::invalid_argument("branch: a value is not finite");
    if (p.radiusRate < 0 || p.rEnd < 0) throw std::invalid_argument("branch: a negative radius rate or length");
    if (!(p.t0 <= p.tDeath && p.tDeath <= p.tOver)) throw std::invalid_argument("branch: expected t0 <= tDeath <= tOver");
    // The reach: y(r) ± ρ_max / cos φ(r) over [0, rEnd] (membership needs |Δy| cos φ ≤ ρ), on
    // samples spaced geometrically from kMinR (where y' is steepest) to rEnd, widened by what
    // they can change between neighbouring samples and by a millimetre. Below kMinR the
    // membership takes φ at kMinR, and y moves by at most D √kMinR = 0.1 D.
    const double rho = reachRadius < 0 ? maxRadius() : std::max(reachRadius, maxRadius());
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    const int n = 512;
    double prev = 0;
    for (int i = 0; i <= n; ++i) {
        const double r = i == 0 ? 0.0 : std::min(p.rEnd, kMinR * std::pow(std::max(1.0, p.rEnd / kMinR), double(i) / n));
        const double slope = slopeY(r);
        const double half = rho * std::sqrt(1 + slope * slope);
        // y' is monotone in r: between two samples |y'| is at most the larger of theirs.
        const double step = std::max(std::fabs(slope), std::fabs(slopeY(prev))) * (r - prev) +
                            rho * std::fabs(slopeY(prev) - slope);
        lo = std::min(lo, axisY(r) - half - step);
        hi = std::max(hi, axisY(r) + half + step);
        prev = r;
    }
    mReachLo = lo - 1.0;
    mReachHi = hi + 1.0;
}

double Branch::axisY(double r) const { return mP.y0 + mP.d * std::sqrt(std::max(0.0, r)) + mP.e * r; }
double Branch::axisTheta(double r) const { return mP.theta0 + mP.g * std::log1p(std::max(0.0, r) / kTwistR); }
double Branch::slopeY(double r) const { return mP.d / (2 * std::sqrt(std::max(r, kMinR))) + mP.e; }
double Branch::twistRate(double r) const { return mP.g / (kTwistR + std::max(0.0, r)); }

Vec3d Branch::axisPoint(double r) const {
    const double th = axisTheta(r);
    return {r * std::cos(th), axisY(r), r * std::sin(th)};
}

Vec3d Branch::axisDirection(double r) const {
    const double rc = std::max(r, kMinR), th = axisTheta(rc), w = rc * twistRate(rc);
    return normalize(Vec3d{std::cos(th) - w * std::sin(th), slopeY(rc), std::sin(th) + w * std::cos(th)});
}

double Branch::radiusAt(double t) const {
    if (t < mP.t0 || t > mP.tOver) return 0;
    return mP.radiusRate * (std::min(t, mP.tDeath) - mP.t0);
}
double Branch::maxRadius() const { return mP.radiusRate * (mP.tDeath - mP.t0); }

KnotState Branch::stateAt(double t) const {
    if (t < mP.t0 || t > mP.tOver) return KnotState::Clear;
    return t <= mP.tDeath ? KnotState::Live : KnotState::Dead;
}

double Branch::distance(const Vec3d& p) const {
    const double r = std::hypot(p.x, p.z);
    if (r > mP.rEnd) return std::numeric_limits<double>::infinity();
    const double theta = r > 0 ? std::atan2(p.z, p.x) : axisTheta(0);
    const double dy = p.y - axisY(r), ds = r * wrapPi(theta - axisTheta(r));
    const double slope = slopeY(r), twist = std::max(r, kMinR) * twistRate(r);
    // cos(atan(x)) = 1 / √(1 + x²)
    return std::sqrt(dy * dy / (1 + slope * slope) + ds * ds / (1 + twist * twist));
}

KnotState Branch::at(const Vec3d& p, double t) const {
    const KnotState s = stateAt(t);
    if (s == KnotState::Clear) return s;
    return distance(p) <= radiusAt(t) ? s : KnotState::Clear;
}

KnotIndex::KnotIndex(std::vector<Branch> branches, double slabMm, double yLo, double yHi)
    : mBranches(std::move(branches)), mSlab(slabMm) {
    if (!(slabMm > 0)) throw std::invalid_argument("knot index: slab height must be > 0");
    if (mBranches.empty()) return;
    double lo = mBranches[0].reachLo(), hi = mBranches[0].reachHi();
    for (const Branch& b : mBranches) lo = std::min(lo, b.reachLo()), hi = std::max(hi, b.reachHi());
    // Only heights in [yLo, yHi] are asked about (the log's).
    lo = std::max(lo, yLo);
    hi = std::min(hi, yHi);
    if (!(lo <= hi)) return;
    mY0 = lo;
    // Slabs of the height asked for, or taller, so that the lists hold at most ~16 entries per
    // branch (a few fat branches over a long log would otherwise fill memory).
    auto entries = [&](double slab) {
        double n = 0;
        for (const Branch& b : mBranches)
            n += std::max(0.0, std::floor((std::min(hi, b.reachHi()) - lo) / slab) -
                                   std::floor((std::max(lo, b.reachLo()) - lo) / slab) + 1);
        return n;
    };
    while (entries(mSlab) > 16.0 * static_cast<double>(mBranches.size()) + 1e5 && mSlab < hi - lo) mSlab *= 2;
    mSlabs.resize(static_cast<size_t>(std::floor((hi - lo) / mSlab)) + 1);
    for (size_t i = 0; i < mBranches.size(); ++i) {
        const Branch& b = mBranches[i];
        if (b.reachHi() < lo || b.reachLo() > hi) continue;
        const auto a = static_cast<size_t>(std::floor((std::max(lo, b.reachLo()) - mY0) / mSlab));
        const auto e = std::min(mSlabs.size() - 1, static_cast<size_t>(std::floor((std::min(hi, b.reachHi()) - mY0) / mSlab)));
        for (size_t k = a; k <= e; ++k) mSlabs[k].push_back(static_cast<int>(i));
    }
}

int64_t KnotIndex::slabIndex(double y) const {
    const double s = std::floor((y - mY0) / mSlab);
    return s >= 0 && s < static_cast<double>(mSlabs.size()) ? static_cast<int64_t>(s) : -1;
}

const std::vector<int>& KnotIndex::slabAt(int64_t index) const {
    static const std::vector<int> kNone;
    return index < 0 ? kNone : mSlabs[static_cast<size_t>(index)];
}

void KnotIndex::candidates(double yLo, double yHi, std::vector<int>& out) const {
    out.clear();
    if (mSlabs.empty() || !(yHi >= yLo)) return;
    const double a = std::floor((yLo - mY0) / mSlab), b = std::floor((yHi - mY0) / mSlab);
    if (b < 0 || a >= static_cast<double>(mSlabs.size())) return;
    const size_t first = static_cast<size_t>(std::max(0.0, a));
    const size_t last = std::min(mSlabs.size() - 1, static_cast<size_t>(b));
    for (size_t s = first; s <= last; ++s)
        for (const int i : mSlabs[s])
            if (mBranches[static_cast<size_t>(i)].reachLo() <= yHi && mBranches[static_cast<size_t>(i)].reachHi() >= yLo)
                out.push_back(i);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
}

namespace {

/// How far from its axis a branch of these parameters can change the stem: the flow's cut-off,
/// or the growth-time blend past a live knot's surface, whichever is farther.
double influenceRadius(const KnotParams& k, const BranchParams& b) {
    return std::max(k.flowReach * b.radiusRate * (b.tDeath - b.t0), b.radiusRate * (b.tDeath - b.t0 + k.blendYears));
}

constexpr double kSlabMm = 20.0;

}  // namespace

std::vector<BranchParams> placeBranches(const KnotParams& k, uint64_t seed, double lengthMm, double barkRadiusMm,
                                        const std::function<double(double)>& birthTime) {
    std::vector<BranchParams> out;
    const double rEnd = k.lengthMm.value_or(barkRadiusMm);
    auto add = [&](double y, double theta, double d, double e, double g, double rate, double life, double occlusion,
                   double end) {
        BranchParams b;
        b.y0 = y;
        b.theta0 = wrapTwoPi(theta);
        b.d = d;
        b.e = e;
        b.g = g;
        b.radiusRate = rate;
        b.t0 = birthTime(y);
        b.tDeath = b.t0 + life;
        b.tOver = b.tDeath + occlusion;
        b.rEnd = end;
        out.push_back(b);
    };
    // Placed branches: each of rise, slope, radius rate and life scaled by 1 + vary·u, u in [−1, 1]
    // hashed per branch; born within `margin` of the log, as far below it as one can rise into it.
    auto placed = [&](uint64_t h, double y, double theta) {
        auto f = [&](uint64_t n) { return 1.0 + k.vary * toSigned(hashNext(h, 10 + n)); };
        add(y, theta, k.rise * f(0), k.slope * f(1), k.twist, k.radiusPerYearMm * f(2), k.lifeYears * f(3),
            k.occlusionYears, rEnd);
    };
    const double rhoMax = k.radiusPerYearMm * (1 + k.vary) * (k.lifeYears * (1 + k.vary) + k.blendYears);
    // (At most 10 m: a branch born farther from the log than that reaching into it is no tree's.)
    const double margin = std::min(10000.0, (std::fabs(k.rise) * std::sqrt(rEnd) + std::fabs(k.slope) * rEnd) * (1 + k.vary) +
                                                std::max(1.0, k.flowReach) * rhoMax * 2 + k.heightJitterMm + 1.0);
    if (k.placement == KnotPlacement::Whorls) {
        const double spacing = k.whorlSpacingMm;
        const double phase = toUnit(hashCell(seed, Stream::Knot, 0, -1));
        const auto j0 = static_cast<int64_t>(std::floor(-margin / spacing - phase));
        const auto j1 = static_cast<int64_t>(std::ceil((lengthMm + margin) / spacing));
        for (int64_t j = j0; j <= j1; ++j) {
            const double yj = (static_cast<double>(j) + phase) * spacing;
            const double base = kTwoPi * toUnit(hashCell(seed, Stream::Knot, j, 0));
            for (int b = 0; b < k.perWhorl; ++b) {
                const uint64_t h = hashCell(seed, Stream::Knot, j, b + 1);
                const double theta = base + kTwoPi * b / k.perWhorl +
                                     k.azimuthJitterDeg * kPi / 180 * toSigned(hashNext(h, 0));
                placed(h, yj + k.heightJitterMm * toSigned(hashNext(h, 1)), theta);
            }
        }
    } else if (k.placement == KnotPlacement::Scattered) {
        // A Poisson process along the log: per metre, a Poisson count, each uniform within it.
        constexpr double kSegmentMm = 1000.0;
        const auto m0 = static_cast<int64_t>(std::floor(-margin / kSegmentMm));
        const auto m1 = static_cast<int64_t>(std::floor((lengthMm + margin) / kSegmentMm));
        for (int64_t m = m0; m <= m1; ++m) {
            const int64_t n = poisson(hashCell(seed, Stream::Knot, m, 1 << 20), k.perM);
            for (int64_t i = 0; i < n; ++i) {
                const uint64_t h = hashCell(seed, Stream::Knot, m, 1 << 20, i + 1);
                placed(h, (static_cast<double>(m) + toUnit(hashNext(h, 0))) * kSegmentMm,
                       kTwoPi * toUnit(hashNext(h, 1)));
            }
        }
    }
    for (const KnotBranchParams& b : k.branches)
        add(b.yMm, b.azimuthDeg * kPi / 180, b.rise.value_or(k.rise), b.slope.value_or(k.slope), b.twist.value_or(k.twist),
            b.radiusPerYearMm.value_or(k.radiusPerYearMm), b.lifeYears.value_or(k.lifeYears),
            b.occlusionYears.value_or(k.occlusionYears), b.lengthMm.value_or(rEnd));
    return out;
}

namespace {
std::vector<Branch> indexedBranches(const KnotParams& k, const std::vector<BranchParams>& params) {
    std::vector<Branch> out;
    out.reserve(params.size());
    for (const BranchParams& b : params) out.emplace_back(b, influenceRadius(k, b));
    return out;
}
}  // namespace

Knots::Knots(const KnotParams& params, uint64_t seed, double lengthMm, double barkRadiusMm,
             const std::function<double(double)>& birthTime)
    : mP(params),
      mIndex(indexedBranches(params, placeBranches(params, seed, lengthMm, barkRadiusMm, birthTime)), kSlabMm, 0,
             lengthMm) {
    for (const Branch& b : mIndex.branches()) mInfluence.push_back(influenceRadius(mP, b.params()) * (1 + 1e-9) + 1e-9);
}

void Knots::column(double r, double theta, double y, KnotColumn& c) const {
    const int64_t slab = mIndex.slabIndex(y);
    if (c.valid && c.slab == slab && std::memcmp(&c.r, &r, sizeof r) == 0 && std::memcmp(&c.theta, &theta, sizeof theta) == 0)
        return;
    c.valid = true;
    c.slab = slab;
    c.r = r;
    c.theta = theta;
    c.entries.clear();
    const std::vector<Branch>& branches = mIndex.branches();
    for (const int i : mIndex.slabAt(slab)) {
        const Branch& b = branches[static_cast<size_t>(i)];
        if (r > b.params().rEnd) continue;
        KnotColumn::Entry e;
        e.branch = i;
        e.slope = b.slopeY(r);
        e.twist = std::max(r, Branch::kMinR) * b.twistRate(r);
        e.cy = 1 / std::sqrt(1 + e.slope * e.slope);
        e.cs = 1 / std::sqrt(1 + e.twist * e.twist);
        e.arcScaled = r * wrapPi(theta - b.axisTheta(r)) * e.cs;
        // Beyond its influence across the axis at any height: not this column's.
        if (std::fabs(e.arcScaled) >= mInfluence[static_cast<size_t>(i)]) continue;
        e.axisY = b.axisY(r);
        c.entries.push_back(e);
    }
}

KnotEffect Knots::at(double r, double theta, double y, double t, double grainSlope, double rbY) const {
    KnotColumn c;
    column(r, theta, y, c);
    return at(c, y, t, grainSlope, rbY);
}

KnotEffect Knots::at(const KnotColumn& c, double y, double t, double grainSlope, double rbY) const {
    KnotEffect out;
    out.age = t;
    const double r = c.r, theta = c.theta;
    // The branch whose scaled distance |z| = d / ρ is smallest among those whose influence holds
    // the point (docs/knots.md): inside it if |z| <= 1 (the first such branch, in index order).
    int best = -1;
    double bestQ2 = 0, bestXi = 0, bestEta = 0, bestCs = 1, bestCy = 1, bestRho = 0;
    const std::vector<Branch>& branches = mIndex.branches();
    for (const KnotColumn::Entry& e : c.entries) {
        const int i = e.branch;
        const Branch& b = branches[static_cast<size_t>(i)];
        if (y < b.reachLo() || y > b.reachHi()) continue;
        const BranchParams& bp = b.params();
        if (t < bp.t0 || t > bp.tOver) continue;
        const double rho = b.radiusAt(t);
        if (!(rho > 0)) continue;
        const double slope = e.slope, twist = e.twist, cy = e.cy, cs = e.cs;
        const double eta = (y - e.axisY) * cy / rho;
        const double reach = std::max(mP.flowReach, t <= bp.tDeath ? 1 + mP.blendYears * bp.radiusRate / rho : 1.0);
        if (std::fabs(eta) >= reach) continue;
        const double xi = e.arcScaled / rho;
        const double q2 = xi * xi + eta * eta;
        if (q2 >= reach * reach) continue;
        if (q2 <= 1) {
            // Inside: the branch's own rings round its axis, its fibres along it.
            const double d = std::sqrt(q2) * rho;
            const double tb = bp.t0 + d / bp.radiusRate;
            out.touched = true;
            out.state = t <= bp.tDeath ? KnotState::Live : KnotState::Dead;
            Vec3d axis = b.axisDirection(r);
            out.axis = axis.y < 0 ? -axis : axis;
            if (d > 0) {
                // ∇d from d² = (Δy cos φ)² + (Δs cos ψ)², Δy = y − y(r), Δs = r (θ − θ(r)), at
                // fixed φ and ψ (their change with r, where D or G is not 0, is left out): the
                // r-dependence through y(r) and θ(r) makes it perpendicular to the axis (1, r θ', y')
                // but for the Δs / r term, second order in the offset.
                const double dy = eta * rho / cy, dArc = xi * rho / cs;
                const double cy2 = cy * cy, cs2 = cs * cs;
                const Vec3d rHat{std::cos(theta), 0, std::sin(theta)}, thetaHat{-std::sin(theta), 0, std::cos(theta)};
                const Vec3d g = rHat * (-dy * cy2 * slope + dArc * cs2 * ((r > 0 ? dArc / r : 0.0) - twist)) + thetaHat * (dArc * cs2) +
                                Vec3d{0, dy * cy2, 0};
                out.gradAge = g * (1 / (d * bp.radiusRate));
            }
            if (out.state == KnotState::Live) {
                out.age = tb;
                if (mP.blendYears > 0) {  // smooth minimum of the stem's t and the branch's (Larsson)
                    const double h = std::max(mP.blendYears - std::fabs(t - tb), 0.0) / mP.blendYears;
                    out.age = std::min(t, tb) - h * h * mP.blendYears * 0.25;
                }
            } else {
                out.age = tb;
                out.bark = d >= rho - mP.barkMm;
            }
            return out;
        }
        if (best < 0 || q2 < bestQ2) best = i, bestQ2 = q2, bestXi = xi, bestEta = eta, bestCs = cs, bestCy = cy, bestRho = rho;
    }
    if (best < 0) return out;
    const Branch& b = branches[static_cast<size_t>(best)];
    const BranchParams& bp = b.params();
    const double q = std::sqrt(bestQ2);
    // The growth-time blend just outside a live knot: the stem's rings bend into it.
    if (t <= bp.tDeath && mP.blendYears > 0) {
        const double tb = bp.t0 + q * bestRho / bp.radiusRate;
        const double h = std::max(mP.blendYears - std::fabs(t - tb), 0.0) / mP.blendYears;
        if (h > 0) {
            out.touched = true;
            out.age = std::min(t, tb) - h * h * mP.blendYears * 0.25;
        }
    }
    if (!(q < mP.flowReach) || !(rbY > 0) || !(r > 0)) return out;
    // Flow-grain: in the layer's (arc, y) coordinates scaled so the knot's section is the unit
    // circle, the potential flow round it with the free stream along the undeflected fibre (the
    // direction that keeps θ0 constant: (G r / R̄, 1)), its disturbance faded to zero at |z| = k by
    // s(|z|) = 1 − smoothstep((|z| − 1) / (k − 1)). Stream function, in the stream's frame (X
    // along it, Y across): ψ = Y (1 − s / |z|²); the fibre runs along ψ's level lines.
    const double es = grainSlope * r / rbY, ey = 1.0;
    double ax = es * bestCs, ay = ey * bestCy;
    const double an = std::hypot(ax, ay);
    ax /= an;
    ay /= an;  // (cos α, sin α) in the scaled coordinates
    const double X = bestXi * ax + bestEta * ay, Y = -bestXi * ay + bestEta * ax;
    const double u = (q - 1) / (mP.flowReach - 1);
    const double s = 1 - smoothstep(u), ds = -smoothstepDerivative(u) / (mP.flowReach - 1);
    const double qq = s / bestQ2, dqq = ds / bestQ2 - 2 * s / (bestQ2 * q);  // s/|z|² and its d/d|z|
    const double uX = 1 - qq - dqq * Y * Y / q, uY = dqq * X * Y / q;  // ∂ψ/∂Y, −∂ψ/∂X
    // Back to the scaled (ξ, η), then to (arc, y): the scaling's inverse keeps the tangency.
    const double wXi = uX * ax - uY * ay, wEta = uX * ay + uY * ax;
    const double ws = wXi / bestCs, wy = wEta / bestCy;
    out.turn = std::atan2(ey * ws - es * wy, es * ws + ey * wy);
    // The streamline through the point is the one that far upstream lies δY = ψ − Y across the
    // stream: θ0 is that one's (rings and fibre cells follow the deflected fibres).
    const double dY = -qq * Y;
    const double dArc = -dY * ay * bestRho / bestCs, dHeight = dY * ax * bestRho / bestCy;
    out.theta0Shift = dArc / r - grainSlope / rbY * dHeight;
    out.touched = true;
    return out;
}

}  // namespace xylo
