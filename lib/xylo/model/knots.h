// Knots (docs/knots.md): branches born at the pith, their curved axes, their radius growing with
// the stem's growth time, their life (live, dead, overgrown), which points of the log they hold,
// a spatial index so that a point visits only the branches that can reach it, the placement of a
// config's branches and what the knots make of a point of the stem (docs/knots.md): inside a
// knot, or the stem's fibres deflected round one (flow-grain).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "xylo/config/config.h"
#include "xylo/core/vec.h"

namespace xylo {

/// One branch, as docs/knots.md defines it. Lengths in mm, times in years of the stem's growth.
struct BranchParams {
    double y0 = 0;          ///< height where it leaves the pith
    double theta0 = 0;      ///< azimuth there (radians)
    double d = 0;           ///< D of y(r) = y0 + D √r + E r (mm^½)
    double e = 0;           ///< E: the slope far from the pith
    double g = 0;           ///< G of θ(r) = θ0 + G ln(1 + r / 1 mm)
    double radiusRate = 0;  ///< ρ_rate: mm of branch radius per year of the stem's growth
    double t0 = 0;          ///< birth: the stem's growth time at the pith at y0
    double tDeath = 0;      ///< it stops growing (a dead knot beyond)
    double tOver = 0;       ///< overgrown (clear wood beyond)
    double rEnd = 0;        ///< where the branch ends, mm from the pith
};

enum class KnotState : uint8_t { Clear = 0, Live = 1, Dead = 2 };

class Branch {
public:
    /// Throws std::invalid_argument for a branch that cannot be (non-finite values, a negative
    /// rate or length, t0 ≤ tDeath ≤ tOver not holding).
    /// `reachRadius`: how far from the axis (perpendicular, mm) the branch's influence goes, for
    /// its reach along y; below 0, its largest radius.
    explicit Branch(const BranchParams& params, double reachRadius = -1);

    const BranchParams& params() const { return mP; }
    /// Below this distance from the pith the axis' direction is taken at it (y' is unbounded at
    /// r = 0 when D > 0).
    static constexpr double kMinR = 0.01;
    static constexpr double kTwistR = 1.0;  ///< r1 of θ(r), mm

    double axisY(double r) const;       ///< y(r)
    double axisTheta(double r) const;   ///< θ(r)
    double slopeY(double r) const;      ///< y'(r), at max(r, kMinR)
    double twistRate(double r) const;   ///< θ'(r)
    Vec3d axisPoint(double r) const;    ///< a(r), log frame
    Vec3d axisDirection(double r) const;  ///< a'(r) normalised, at max(r, kMinR)

    /// ρ at the stem's growth time t: 0 before t0, ρ_rate (t − t0) to tDeath, constant to tOver, 0 after.
    double radiusAt(double t) const;
    double maxRadius() const;  ///< ρ(tDeath)
    KnotState stateAt(double t) const;

    /// The distance of `p` (log frame) from the axis, perpendicular to it, in the tangent plane
    /// of the cylinder through p: √((Δy cos φ)² + (Δs cos ψ)²) (docs/knots.md, "Membership");
    /// +∞ beyond rEnd.
    double distance(const Vec3d& p) const;
    /// What the branch makes of `p`, where the stem's growth time is `t`: Live or Dead inside
    /// the knot (d ≤ ρ(t)), Clear outside it or beyond its life.
    KnotState at(const Vec3d& p, double t) const;

    /// Heights no point of the knot lies beyond, whatever the growth time: [yLo, yHi].
    double reachLo() const { return mReachLo; }
    double reachHi() const { return mReachHi; }

private:
    BranchParams mP;
    double mReachLo = 0, mReachHi = 0;
};

/// The branches binned by their reach along the tree axis into slabs of a fixed height: a point
/// (or a column of points) visits only the branches of its slabs.
class KnotIndex {
public:
    /// Heights outside [yLo, yHi] have no candidates (the log's: nothing else is asked about).
    KnotIndex(std::vector<Branch> branches, double slabMm, double yLo = -1e300, double yHi = 1e300);
    const std::vector<Branch>& branches() const { return mBranches; }
    /// The indices of the branches whose reach meets [yLo, yHi], ascending, each once.
    void candidates(double yLo, double yHi, std::vector<int>& out) const;
    /// The slab holding height y (−1: none), and its branches (a superset of those whose reach
    /// holds a height of the slab; none for −1).
    int64_t slabIndex(double y) const;
    const std::vector<int>& slabAt(int64_t index) const;

private:
    std::vector<Branch> mBranches;
    double mSlab, mY0 = 0;
    std::vector<std::vector<int>> mSlabs;
};

/// What the knots make of one point of the stem.
struct KnotEffect {
    KnotState state = KnotState::Clear;  ///< inside a knot: Live or Dead
    bool bark = false;                   ///< in a dead knot's bark ring
    bool touched = false;                ///< anything below differs from the knot-free point
    double age = 0;                      ///< the growth time its rings are looked up at (touched)
    Vec3d axis{0, 1, 0};                 ///< inside: the branch's direction (y >= 0)
    /// Inside: the gradient of the branch's growth time (years/mm), perpendicular to its axis and
    /// pointing away from it (zero on the axis): the knot's own radial direction.
    Vec3d gradAge{0, 0, 0};
    double theta0Shift = 0;              ///< around: θ0 moves to the streamline's (radians)
    double turn = 0;                     ///< around: the fibre turns about ∇t by this, from ŷ toward θ̂ (radians)
};

/// The branches that can reach one column of points (one r and θ) within one slab of heights,
/// with what depends on r and θ alone: a column's points (a voxel column, 8 heights) share it.
struct KnotColumn {
    struct Entry {
        int branch;
        double axisY;      ///< y(r)
        double slope;      ///< y'(r)
        double twist;      ///< r θ'(r)
        double cy, cs;     ///< cos φ, cos ψ
        double arcScaled;  ///< Δs cos ψ: the arc from the axis, scaled
    };
    bool valid = false;
    int64_t slab = -1;
    double r = 0, theta = 0;
    std::vector<Entry> entries;
};

/// A config's knots: its branches placed (docs/knots.md, "Placement") and indexed, and what they
/// make of a point.
class Knots {
public:
    /// @param birthTime the stem's growth time at the pith at a height (t0 of a branch born there)
    /// @param barkRadiusMm the log's largest radius (where an unbounded branch ends)
    Knots(const KnotParams& params, uint64_t seed, double logLengthMm, double barkRadiusMm,
          const std::function<double(double yMm)>& birthTime);

    const KnotParams& params() const { return mP; }
    const KnotIndex& index() const { return mIndex; }

    /// The point at distance r from the pith, azimuth θ, height y, where the stem's growth time is
    /// t, its grain slope dΦ/dy is `grainSlope` and the layer's mean radius at this height is `rbY`.
    /// Far from every knot (beyond the flow's cut-off and the growth-time blend) `touched` is false:
    /// the point is the knot-free field's, bit for bit.
    KnotEffect at(double r, double theta, double y, double t, double grainSlope, double rbY) const;
    /// The same, for a point of a column filled by column() (the results are the same bit for bit).
    KnotEffect at(const KnotColumn& column, double y, double t, double grainSlope, double rbY) const;
    /// Fills `column` for the column (r, θ) at height y, unless it already holds that column's slab.
    void column(double r, double theta, double y, KnotColumn& column) const;

private:
    KnotParams mP;
    KnotIndex mIndex;
    std::vector<double> mInfluence;  ///< per branch: how far across its axis it reaches, mm
};

/// The branches a config's [knots] places (whorls, scattered, listed), as Knots indexes them.
std::vector<BranchParams> placeBranches(const KnotParams& params, uint64_t seed, double logLengthMm,
                                        double barkRadiusMm, const std::function<double(double yMm)>& birthTime);

}  // namespace xylo
