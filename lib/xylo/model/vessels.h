// Vessels (docs/model.md "Vessels", paper §5): circles on the y = 0 end face, carried through the
// log by the grain. Diffuse-porous vessels are a Poisson process per tile of the end face;
// ring-porous ones are rows along each ring boundary; semi-ring-porous is both, with the
// diffuse density and radius falling across the year. The generation tiles are global
// (aligned at the pith), so any region sees the same vessels.
//
// A point is looked up by its end-face coordinates (t, θ0), never by its Cartesian end-face
// position: each vessel keeps its centre in (t, θ) with the second-order jet of R(t, θ) there,
// and the end-face distance from the centre is |p − c|² = (R − Rc)² + 4·R·Rc·sin²(Δθ/2), with
// R expanded to second order about the centre. The third-order terms leave an error of about
// width_jitter·(r/w)² + (ring harmonics' third derivative)·(r/R)² of a vessel's radius r —
// under 0.1 % for real woods — and every voxel is spared an evaluation of the harmonics at θ0.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "xylo/config/config.h"
#include "xylo/core/subsamples.h"
#include "xylo/core/vec.h"

namespace xylo {

class Rings;

class Vessels {
public:
    /// One vessel: its centre in (t years, θ radians) on the end face, its radius (mm) and R's
    /// jet at the centre (mm, per year, per radian).
    struct Vessel {
        double t, theta;
        float radius;
        float r, rt, rth, rtt, rtth, rthth;
        float tExtent, thetaExtent;  ///< half extents of the disc in (t, θ), with a margin
        /// The centre on the end face, mm (x, z).
        Vec2d centre() const;
    };

    /// Generates the vessels whose centres lie in the end-face annulus of growth times
    /// [tLo, tHi] (clamped to the log). `footprintMm`, the size of the footprints queries will
    /// ask about, sets the look-up buckets (never which vessels exist).
    Vessels(const VesselParams& params, const Rings& rings, std::pair<double, double> ageRange, uint64_t seed,
            double footprintMm = 0);

    bool enabled() const { return mKind != VesselKind::None; }
    size_t count() const { return mVessels.size(); }
    size_t memoryBytes() const;
    const std::vector<Vessel>& vessels() const { return mVessels; }

    /// The largest radius any vessel can have (mean + 4 sd), mm.
    double maxRadiusMm() const { return mMaxRadius; }

    /// Fraction of a footprint inside vessels. The footprint's point has end-face coordinates
    /// (t, θ0); its half-axis k moves them by (axisT[k], axisTheta[k]), so subsample s sits at
    /// (t, θ0) + Σ_k a[k][s]·(axisT[k], axisTheta[k]). pattern.n = 0 is the point query (0 or 1).
    double occupancy(double tYears, double theta0Rad, const double axisT[3], const double axisTheta[3],
                     const SubsamplePattern& pattern) const;

    /// False only if no vessel can reach a footprint whose (t, θ0) window lies in
    /// [tLo, tHi] × [θmid − θhalf, θmid + θhalf] (θ on the circle): then occupancy() is exactly
    /// 0 for every such query, which a block of nearby queries can skip (a conservative test,
    /// a bucket and a margin wider than the queries').
    bool mayReach(double tLo, double tHi, double thetaMidRad, double thetaHalfRad) const;
    /// The vessels mayReach() finds for that window, each once (indices into vessels()), so
    /// that many queries inside the window look at those alone.
    void near(double tLo, double tHi, double thetaMidRad, double thetaHalfRad, std::vector<uint32_t>& out) const;
    /// occupancy() among the given vessels only, with the footprint's reach given (Σ_k |axisT[k]|
    /// and Σ_k |axisTheta[k]|, summed in k order, as occupancy() above sums them). With the list
    /// near() gives for a window that holds the query's (t, θ0) ± its reach, the same number.
    double occupancy(const uint32_t* candidates, int count, double tYears, double theta0Rad, const double axisT[3],
                     const double axisTheta[3], double reachT, double reachTheta,
                     const SubsamplePattern& pattern) const;

    /// Vessels per ring-porous row: round(P·2πR̄(j)).
    static int64_t ringCount(double perMm, double meanRadiusMm);

    /// Bytes the vessels of an annulus would take, estimated before generating them.
    static double estimateBytes(const VesselParams& params, const Rings& rings, double tLo, double tHi);

private:
    static double tileSize(const VesselParams& p);
    void add(const Rings& rings, double t, double theta, double radius);
    void buildIndex(const Rings& rings, double footprintMm);
    /// Calls f(index) for each vessel entered in the buckets of rows r0..r1 (clamped) whose
    /// angles come within thetaHalf of theta, until f returns true; a vessel in two buckets is
    /// met twice. Returns whether f stopped it.
    template <class F>
    bool forEachInBuckets(int64_t r0, int64_t r1, double theta, double thetaHalf, F&& f) const;
    /// The same for the vessels that pass mayReach()'s test for a window.
    template <class F>
    bool forEachInWindow(double tLo, double tHi, double thetaMid, double thetaHalf, F&& f) const;
    /// The occupancy of one query among the vessels visit(f) offers (f(index) returns true to
    /// stop: the footprint is full); visitAll(f) offers the rest when the short list overflows.
    template <class Visit, class VisitAll>
    double occupancyOf(Visit&& visit, VisitAll&& visitAll, double t, double theta, double reachT, double reachTheta,
                       const double axisT[3], const double axisTheta[3], const SubsamplePattern& pattern) const;

    VesselKind mKind;
    double mMaxRadius = 0;
    std::vector<Vessel> mVessels;
    // The look-up index: rows of growth time, each split into equal angular bins (CSR).
    double mRowYears = 1, mInvRowYears = 1;
    int64_t mRowLo = 0, mRows = 0;
    std::vector<int32_t> mRowBins;      ///< bins of each row
    std::vector<uint32_t> mRowFirstBin; ///< index of each row's first bin, mRows + 1
    std::vector<uint32_t> mBinStart;    ///< CSR offsets into mOrder, bins + 1
    std::vector<uint32_t> mOrder;       ///< vessel indices, bin by bin

};

}  // namespace xylo
