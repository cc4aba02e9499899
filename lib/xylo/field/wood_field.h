// The one wood field: what the wood is at a point of the log, for a point, a lattice of
// points (a block of voxels, a plane of pixels) or a list of points (a mesh surface).
//
// Every attribute is looked up on the end face at (t, θ0) — the growth time T(r, θ, y) and
// the fibre's start angle θ0 = θ − Φ(t, y)/R̄(t, y) (MODEL.md, eq. 3) — so any sub-region can
// be evaluated alone and every value is a pure function of the point and its footprint.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "xylo/config/config.h"
#include "xylo/core/vec.h"
#include "xylo/model/fiber_cells.h"
#include "xylo/model/grain.h"
#include "xylo/model/profile.h"
#include "xylo/model/rays.h"
#include "xylo/model/rings.h"
#include "xylo/model/vessels.h"

namespace xylo {

/// The extent a sample stands for: points p + Σ a_k·halfAxis[k], a in [−1, 1]³ (mm, log
/// frame). A voxel's footprint is its three half-edges; a pixel's two in-plane half-edges and a
/// zero third. All zero: a point sample. Vessel and ray occupancy average subsamples over it.
struct Footprint {
    Vec3d halfAxis[3];
    static Footprint voxel(double voxelMm) {
        const double h = 0.5 * voxelMm;
        return {{Vec3d{h, 0, 0}, Vec3d{0, h, 0}, Vec3d{0, 0, h}}};
    }
    bool isPoint() const { return halfAxis[0] == Vec3d{} && halfAxis[1] == Vec3d{} && halfAxis[2] == Vec3d{}; }
};

/// Everything the field knows at one point, in double precision.
struct WoodSample {
    bool inside = false;        ///< inside the log (0 <= y <= length, r <= bark radius)
    double ageYears = 0;        ///< growth time t
    double theta0Rad = 0;       ///< end-face angle of the fibre through the point, [0, 2π)
    double meanRadiusMm = 0;    ///< R̄(t)
    double grainSlope = 0;      ///< G(t, y)
    double latewood = 0;        ///< λ in [0, 1]
    double ringReflectance = 0; ///< the ring profile before shift, rays and vessels
    double fiberShift = 0;      ///< brightness shift of the fibre cell
    double reflectance = 0;     ///< the paper's value, in [0, 1]
    Rgb color{0, 0, 0};         ///< linear RGB albedo
    double densityGcm3 = 0;
    double vessel = 0;          ///< occupancy in [0, 1]
    double ray = 0;             ///< occupancy in [0, 1]
    Vec3d fiber{0, 1, 0};       ///< unit fibre direction, log frame, y component >= 0
    Vec3d gradAge, gradTheta0;  ///< ∇t (years/mm) and ∇θ0 (rad/mm)
};

/// A lattice of points origin + i·step[0] + j·step[1] + k·step[2]; the result for (i, j, k)
/// goes to index i·stride[0] + j·stride[1] + k·stride[2] of each output array.
struct Lattice {
    Vec3d origin;
    Vec3d step[3];
    int count[3] = {1, 1, 1};
    int64_t stride[3] = {0, 0, 0};
};

/// Output arrays of a lattice evaluation; null pointers are not computed. Points outside the
/// log get inside = 0 and zeros everywhere.
struct FieldOutputs {
    uint8_t* inside = nullptr;
    float* age = nullptr;
    float* reflectance = nullptr;
    float* density = nullptr;
    float* vessel = nullptr;
    float* ray = nullptr;
    float* color = nullptr;  ///< 3 floats per point
    float* fiber = nullptr;  ///< 3 floats per point
};

class WoodField {
public:
    /// @param domain the region of the log frame (mm) this field will be asked about; it bounds
    /// the vessel tables. Unset: the whole log.
    /// @param footprintMm the typical footprint size (a voxel, a pixel) queries will use; it
    /// tunes look-up tables and never changes a result.
    explicit WoodField(const LogConfig& config, std::optional<BoxMm> domain = std::nullopt, double footprintMm = 0);
    ~WoodField();

    const LogConfig& config() const { return mConfig; }
    const Rings& rings() const { return mRings; }
    const Grain& grain() const { return mGrain; }
    const Vessels& vessels() const { return mVessels; }

    /// The log's bounding box, mm.
    BoxMm logBounds() const { return logBounds(mRings, mConfig); }
    static BoxMm logBounds(const Rings& rings, const LogConfig& config);
    /// The bark's radius at direction θ and height y (rings and taper, capped by radius_mm).
    double barkRadius(double thetaRad, double yMm) const;
    /// The largest bark radius anywhere (a bound).
    double maxRadius() const { return mMaxRadius; }

    /// Everything at one point. `footprint` sets the anti-aliasing of vessel and ray occupancy.
    WoodSample sample(const Vec3d& pLog, const Footprint& footprint = {}) const;

    /// The attributes the outputs ask for, at every point of the lattice.
    void sample(const Lattice& lattice, const Footprint& footprint, const FieldOutputs& out) const;

    /// Bytes the field's tables take (for the memory estimate of a bake).
    size_t memoryBytes() const;
    /// Bytes the tables of a field over `domain` would take, without building them.
    static double estimateBytes(const LogConfig& config, std::optional<BoxMm> domain);

    /// Growth-time range of the end-face annulus a domain can reach (clamped to the log).
    /// (tLo, tHi), with a year of margin for footprints that reach past the domain.
    static std::pair<double, double> ageRange(const Rings& rings, const LogConfig& config, const BoxMm& domain);

private:
    struct Column;
    struct Subsamples;
    struct PointState;
    struct Scratch;
    struct RayList;
    struct AxialMemo;
    void columnAt(double x, double z, Column& c) const;
    /// Stage one: inside?, t, θ0 and (if asked) their gradients.
    void locate(Column& c, double y, const Grain::Axial& axial, bool wantGradients, PointState& p) const;
    /// Where some points (a block, or a column of it) lie in (t, θ0 − thetaRef, y), each widened
    /// by its footprint's reach; and the smallest R̄ among them.
    struct Window {
        bool any = false;
        double tLo = 1e300, tHi = -1e300, dLo = 1e300, dHi = -1e300, yLo = 1e300, yHi = -1e300, rMin = 1e300;
        /// The union with another window relative to the same angle.
        void add(const Window& o) {
            any = any || o.any;
            tLo = std::min(tLo, o.tLo);
            tHi = std::max(tHi, o.tHi);
            dLo = std::min(dLo, o.dLo);
            dHi = std::max(dHi, o.dHi);
            yLo = std::min(yLo, o.yLo);
            yHi = std::max(yHi, o.yHi);
            rMin = std::min(rMin, o.rMin);
        }
    };
    /// Stage two: the rays some point of a window (a block) can reach; thetaMid, the angle it is
    /// relative to, becomes the list's reference.
    void gatherRays(const Window& window, double thetaMid, RayList& out) const;
    static void window(const PointState* points, int count, double thetaRef, Window& out);
    /// θ0 of the first of `points` inside the log (false: none is).
    static bool firstTheta0(const PointState* points, int count, double& theta0);
    /// The rays of a block's list that some point of a window (a column of it) can reach.
    void selectRays(const Window& window, const RayList& block, RayList& out) const;
    /// A located point's footprint in (t, θ0, y): its half-axes and how far it reaches.
    static void projectFootprint(const Subsamples* sub, PointState& p);
    /// The vessels that can reach some point of a column window (relative to thetaRef).
    void vesselsNear(const Window& window, double thetaRef, std::vector<uint32_t>& out) const;
    /// Stage three: every attribute of one located point; `vessels`, if given, lists every
    /// vessel that can reach it.
    void attributes(const PointState& p, const Subsamples* sub, const RayList& rays,
                    const std::vector<uint32_t>* vessels, FiberCells::Cache& cells, WoodSample& s) const;
    static void store(const WoodSample& s, int64_t index, const FieldOutputs& out);
    void makeSubsamples(const Footprint& footprint, Subsamples& out) const;

    LogConfig mConfig;
    Rings mRings;
    Grain mGrain;
    FiberCells mCells;
    RingProfile mProfile;
    Vessels mVessels;
    Rays mRays;
    double mMaxRadius;
    /// Unique per field object, so that per-thread scratch never mixes two fields' columns.
    uint64_t mId;
    static uint64_t nextId();
};

}  // namespace xylo
