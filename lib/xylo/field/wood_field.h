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
#include "xylo/model/grain.h"
#include "xylo/model/knots.h"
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

    WoodField(WoodField&&) noexcept;
    WoodField& operator=(WoodField&&) noexcept;

    const LogConfig& config() const;
    const Rings& rings() const;
    const Grain& grain() const;
    const Vessels& vessels() const;
    /// The config's knots, or null when it has none.
    const Knots* knots() const;

    /// The log's bounding box, mm.
    BoxMm logBounds() const { return logBounds(rings(), config()); }
    static BoxMm logBounds(const Rings& rings, const LogConfig& config);
    /// The bark's radius at direction θ and height y (rings and taper, capped by radius_mm).
    double barkRadius(double thetaRad, double yMm) const;
    /// The largest bark radius anywhere (a bound).
    double maxRadius() const;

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
    /// The model's parts, the stages of a query and their per-thread scratch (wood_field.cpp).
    class Impl;
    std::unique_ptr<Impl> mImpl;
};

}  // namespace xylo
