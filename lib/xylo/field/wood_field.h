// The one wood field: what the wood is at a point of the log, for a point, a lattice of
// points (a block of voxels, a plane of pixels) or a list of points (a mesh surface).
//
// Every attribute is looked up on the end face at (t, θ0) — the growth time T(r, θ, y) and
// the fibre's start angle θ0 = θ − Φ(t, y)/R̄(t, y) (docs/model.md eq. 18, the paper's eq. 3 with
// the mean radius) — so any sub-region can be evaluated alone and every value is a pure
// function of the point and its footprint.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "xylo/config/attributes.h"
#include "xylo/config/config.h"
#include "xylo/core/vec.h"
#include "xylo/model/fiber_cells.h"
#include "xylo/model/grain.h"
#include "xylo/model/knots.h"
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
    /// A voxel of the log frame's axes, `voxelMm` on a side.
    static Footprint voxel(double voxelMm) {
        const double h = 0.5 * voxelMm;
        return {{Vec3d{h, 0, 0}, Vec3d{0, h, 0}, Vec3d{0, 0, h}}};
    }
    /// A voxel whose edges are these vectors (mm, log frame): a voxel of a grid rotated in the
    /// log. With the log frame's axes it is voxel(edge length), bit for bit.
    static Footprint voxel(const Vec3d& edge0, const Vec3d& edge1, const Vec3d& edge2) {
        return {{edge0 * 0.5, edge1 * 0.5, edge2 * 0.5}};
    }
    bool isPoint() const { return halfAxis[0] == Vec3d{} && halfAxis[1] == Vec3d{} && halfAxis[2] == Vec3d{}; }
};

/// A lattice of points: point (i, j, k) is origin + step[0]·i + step[1]·j + step[2]·k, summed
/// in that order (point(), which the field uses too); its result goes to index
/// i·stride[0] + j·stride[1] + k·stride[2] of each output array.
struct Lattice {
    Vec3d origin;
    Vec3d step[3];
    int count[3] = {1, 1, 1};
    int64_t stride[3] = {0, 0, 0};
    Vec3d point(int i, int j, int k) const { return origin + step[0] * i + step[1] * j + step[2] * k; }
};

/// Where a query's results go: the attributes asked for, each into an array of
/// attribute.components() floats per point, and (optionally) whether each point is inside the
/// log. Points outside the log get inside = 0 and zeros in every array.
struct FieldOutputs {
    static constexpr int kMaxAttributes = 16;
    struct Output {
        const Attribute* attribute;
        float* data;
    };
    uint8_t* inside = nullptr;
    Output outputs[kMaxAttributes];
    int count = 0;

    /// Asks for `attribute` into `data`; std::logic_error past kMaxAttributes outputs.
    FieldOutputs& add(const Attribute& attribute, float* data);
    /// The array an attribute goes to, or null.
    float* find(const Attribute& attribute) const;
    /// Whether some attribute asked for needs the gradients of t and θ0 (the fibre does).
    bool needsGradients() const;

private:
    friend class WoodField;
    /// The outputs as the field stores them for every point, a branch-free loop for each kind:
    /// one component or three, clamped to [0, 1] or not; where the value is in WoodSample. Kept
    /// by add().
    struct Store {
        float* data;
        size_t sampleOffset;
    };
    enum { kOne, kOneClamped, kThree, kThreeClamped, kStoreKinds };
    Store mStore[kStoreKinds][kMaxAttributes];
    int mStoreCount[kStoreKinds] = {0, 0, 0, 0};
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
    /// The config's knots, or null when it has none.
    const Knots* knots() const { return mKnots.get(); }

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

    /// The attributes the outputs ask for at a list of points, each with its own footprint
    /// (texels on a surface): the result for points[i] goes to index i of each output array.
    /// `footprints` null: every point is a point sample. Results are those of sample(points[i],
    /// footprints[i]) (the tests check it bit for bit, for scattered points and for a lattice's
    /// points in any order). Points near each other in the list share look-ups (ring rows,
    /// rays, vessels), and runs of points with the same x and z (a column along the tree axis)
    /// share their column, so a coherent order (a texture's rows, a leaf's columns) is as fast
    /// per point as a lattice; a scattered order is as right, and slower.
    void sample(const Vec3d* pointsLog, const Footprint* footprints, size_t count, const FieldOutputs& out) const;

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
    struct FootprintAxes;
    struct PointState;
    struct Scratch;
    struct RayList;
    struct AxialMemo;
    void columnAt(double x, double z, Column& c) const;
    /// Column slot `slot` of the scratch made to hold (x, z)'s column: kept if it already does
    /// (the memo, compared bit for bit), else filled. Slots below `slot` must be valid.
    void keptColumn(Scratch& sc, int slot, double x, double z) const;
    /// Stage one: inside?, t, θ0 and (if asked) their gradients.
    void locate(Column& c, double y, const Grain::Axial& axial, bool wantGradients, PointState& p) const;
    void locateStem(Column& c, double y, const Grain::Axial& axial, bool wantGradients, PointState& p) const;
    /// Stage three inside a knot: the branch's wood.
    void knotAttributes(const PointState& p, WoodSample& s) const;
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
    /// A located point's footprint in (t, θ0, y): its half-axes and how far it reaches (none for a
    /// point sample, or when the pattern has no subsamples).
    static void projectFootprint(const FootprintAxes& axes, PointState& p);
    /// The vessels that can reach some point of a column window (relative to thetaRef).
    void vesselsNear(const Window& window, double thetaRef, std::vector<uint32_t>& out) const;
    /// Stage three: every attribute of one located point; `vessels`, if given, lists every
    /// vessel that can reach it.
    void attributes(const PointState& p, const Subsamples& sub, const RayList& rays,
                    const std::vector<uint32_t>* vessels, FiberCells::Cache& cells, WoodSample& s) const;
    /// Stages two and three for the located points sc.points[0, count) of a block, whose runs of
    /// equal column index are its columns: each point's attributes stored at sc.outIndex[i] of
    /// `out`, or (`keep` given, a block of one point) kept there. One function for every query,
    /// so that the compiler inlines the stages into it as it did when there was one query.
    void finishBlock(Scratch& sc, int count, const FieldOutputs* out, WoodSample* keep) const;
    static void store(const WoodSample& s, int64_t index, const FieldOutputs& out);
    /// This thread's scratch, its column memo cleared if it last served another field.
    Scratch& scratch() const;
    /// The subsample pattern of the config's bake.samples (kept while that does not change).
    void makeSubsamples(Subsamples& out) const;

    LogConfig mConfig;
    Rings mRings;
    Grain mGrain;
    FiberCells mCells;
    RingProfile mProfile;
    Vessels mVessels;
    Rays mRays;
    std::unique_ptr<Knots> mKnots;
    double mMaxRadius;
    /// Unique per field object, so that per-thread scratch never mixes two fields' columns.
    uint64_t mId;
    static uint64_t nextId();
};

}  // namespace xylo
