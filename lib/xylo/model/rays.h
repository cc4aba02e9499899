// Rays (docs/model.md "Rays", beyond the paper): radial ribbons at constant θ0 spanning
// length_years of growth time, lens-shaped in the tangential section (width × height),
// placed by a Poisson process on tiles of (growth time, angle, height). Generated on the fly
// from the tiles' hashes: nothing is stored, and any region sees the same rays.
#pragma once

#include <cstdint>
#include <vector>

#include "xylo/config/config.h"
#include "xylo/core/subsamples.h"
#include "xylo/core/vec.h"

namespace xylo {

class Rings;

class Rays {
public:
    Rays(const RayParams& params, const Rings& rings, uint64_t seed);

    bool enabled() const { return mOn; }

    /// Reach of a footprint in (t years, θ0 radians, y mm): no subsample lies farther.
    struct Reach {
        double dt, dTheta, dy;
    };

    /// One ray: centre in (t, θ0, y), half extents (years; mm tangential; mm axial).
    /// `dTheta` is the centre's angle relative to the gather's thetaMid, in [−π, π).
    struct Ray {
        double tc, thetaC, yc, halfL, halfW, halfH;
        double dTheta, invHalfW, invHalfH;
        double tSpan, ySpan;  ///< (1 + |tc|) + halfL and (1 + |yc|) + halfH, select()'s margin terms
    };

    /// Appends the rays that can reach some point with t in [tLo, tHi], θ0 within thetaHalf of
    /// thetaMid (radians) and y in [yLo, yHi], where R̄(t) >= minMeanRadiusMm. Returns whether
    /// such a point and such a ray may lie more than half a turn apart relative to thetaMid (a
    /// window about the pith, which spans every θ0): occupancy() must then wrap their difference.
    bool gather(double tLo, double tHi, double thetaMid, double thetaHalf, double yLo, double yHi,
                double minMeanRadiusMm, std::vector<Ray>& out) const;

    /// Appends the rays of `list` that some point with t in [tLo, tHi], θ0 − thetaMid (the
    /// gather's) in [dLo, dHi] and y in [yLo, yHi], where R̄(t) >= minMeanRadiusMm, can reach: a
    /// pre-selection for the occupancy of a few nearby points (a lattice's column). The box is
    /// widened by a margin far above rounding, so occupancy() over the selection gives every
    /// such point exactly the answer it gives over `list`. `wraps`: what gather() returned for
    /// `list` (then a ray a turn away from the box counts too).
    static void select(const std::vector<Ray>& list, bool wraps, double tLo, double tHi, double dLo, double dHi,
                       double yLo, double yHi, double minMeanRadiusMm, std::vector<Ray>& out);

    /// Fraction of a footprint inside the rays of `list`, the footprint linearised in (t, θ0, y);
    /// pattern.n = 0 is the point query (0 or 1). `meanRadiusMm` is R̄(t) at the point;
    /// `dTheta0` is θ0 − thetaMid of the gather, wrapped into [−π, π); `wraps` is what gather()
    /// returned (with it, a difference from a ray beyond ±π is taken a turn the other way).
    /// The footprint's half-axis k changes (t, θ0, y) by (axisT[k], axisTheta[k], axisY[k]).
    static double occupancy(const Ray* list, int count, bool wraps, double tYears, double dTheta0, double yMm,
                            double meanRadiusMm, const double axisT[3], const double axisTheta[3],
                            const double axisY[3], const SubsamplePattern& pattern, const Reach& reach);

private:
    struct Row {
        int arcs;            ///< tiles around the circumference
        double p0;           ///< e^{−λ}: the chance a tile holds no ray
        double lambda;
    };
    const Row* row(int64_t i) const;

    bool mOn;
    double mWidth, mHeight, mLengthYears, mTileY;
    double mArcTileMm;
    uint64_t mSeed;
    std::vector<Row> mRows;
};

}  // namespace xylo
