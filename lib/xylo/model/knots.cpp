// Branch geometry, life and membership (docs/knots.md), and the index over branches.
#include "xylo/model/knots.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace xylo {

Branch::Branch(const BranchParams& p) : mP(p) {
    for (const double v : {p.y0, p.theta0, p.d, p.e, p.g, p.radiusRate, p.t0, p.tDeath, p.tOver, p.rEnd})
        if (!std::isfinite(v)) throw std::invalid_argument("branch: a value is not finite");
    if (p.radiusRate < 0 || p.rEnd < 0) throw std::invalid_argument("branch: a negative radius rate or length");
    if (!(p.t0 <= p.tDeath && p.tDeath <= p.tOver)) throw std::invalid_argument("branch: expected t0 <= tDeath <= tOver");
    // The reach: y(r) ± ρ_max / cos φ(r) over [0, rEnd] (membership needs |Δy| cos φ ≤ ρ), on
    // samples spaced geometrically from kMinR (where y' is steepest) to rEnd, widened by what
    // they can change between neighbouring samples and by a millimetre. Below kMinR the
    // membership takes φ at kMinR, and y moves by at most D √kMinR = 0.1 D.
    const double rho = maxRadius();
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

KnotIndex::KnotIndex(std::vector<Branch> branches, double slabMm) : mBranches(std::move(branches)), mSlab(slabMm) {
    if (!(slabMm > 0)) throw std::invalid_argument("knot index: slab height must be > 0");
    if (mBranches.empty()) return;
    double lo = mBranches[0].reachLo(), hi = mBranches[0].reachHi();
    for (const Branch& b : mBranches) lo = std::min(lo, b.reachLo()), hi = std::max(hi, b.reachHi());
    mY0 = lo;
    mSlabs.resize(static_cast<size_t>(std::floor((hi - lo) / mSlab)) + 1);
    for (size_t i = 0; i < mBranches.size(); ++i) {
        const auto a = static_cast<size_t>(std::floor((mBranches[i].reachLo() - mY0) / mSlab));
        const auto b = std::min(mSlabs.size() - 1, static_cast<size_t>(std::floor((mBranches[i].reachHi() - mY0) / mSlab)));
        for (size_t s = a; s <= b; ++s) mSlabs[s].push_back(static_cast<int>(i));
    }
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

}  // namespace xylo
