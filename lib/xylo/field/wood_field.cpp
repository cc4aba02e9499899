// The wood field: T and Φ look-ups, the fibre direction as ∇t × ∇θ0, and the end-face
// attributes. Points are evaluated in blocks of up to 8³: first the coordinates (t, θ0) and
// their gradients per point, then the rays near the whole block at once, then the attributes.
#include "xylo/field/wood_field.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "xylo/model/fiber_cells.h"
#include "xylo/model/layer_shift.h"
#include "xylo/model/profile.h"
#include "xylo/model/rays.h"

namespace xylo {

namespace {
/// Below this radius (mm) the direction θ is undefined: the pith (docs/model.md "The pith").
constexpr double kPithMm = 1e-6;
constexpr int kBlockDim = 8;
constexpr int kBlockPoints = kBlockDim * kBlockDim * kBlockDim;
/// A point list's block holds at most this many columns (runs of points with one x and z): as
/// many as a lattice block's, so that a list of a leaf's columns is one block, while a list of
/// scattered points (texels) gathers rays and vessels over a small window.
constexpr int kListColumns = kBlockDim * kBlockDim;
/// ... and no point farther along an axis from its first than the larger of these: a few mm, or
/// 16 of the first point's footprints (a leaf of 8 voxels fits with room to spare).
constexpr double kListBlockMm = 4.0;
constexpr double kListBlockFootprints = 16.0;

float clamp01f(double v) { return static_cast<float>(std::clamp(v, 0.0, 1.0)); }

const SubsamplePattern kPointPattern{};  // n = 0: a point sample
}  // namespace

/// The field's parts and the stages of a query: WoodField's private implementation, so that
/// its header shows only the queries.
class WoodField::Impl {
public:
    Impl(const LogConfig& config, std::optional<BoxMm> domain, double footprintMm);
    double barkRadius(double thetaRad, double yMm) const;
    size_t memoryBytes() const;
    WoodSample sample(const Vec3d& pLog, const Footprint& footprint) const;
    void sample(const Lattice& lattice, const Footprint& footprint, const FieldOutputs& out) const;
    void sample(const Vec3d* pointsLog, const Footprint* footprints, size_t count, const FieldOutputs& out) const;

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
    LayerShift mShift;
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

struct WoodField::Impl::Column {
    double x, z, r, invR, theta;
    Vec3d rHat, thetaHat;
    Rings::Angle angle;
    double barkNoTaperMm;  ///< R(years, θ)
    bool pith;
    Rings::Cache cache;    ///< table rows of this direction (pure; see Rings::Cache)
    KnotColumn knots;      ///< the branches that can reach it, in one slab of heights (pure)
};

/// The subsample pattern of every footprint that is not a point (bake.samples subsamples).
struct WoodField::Impl::Subsamples {
    int n = 0;
    int patternFor = -1;  ///< the sample count `pattern` was filled for
    SubsamplePattern pattern;
};

/// A footprint's half-axes, ready to project gradients onto.
struct WoodField::Impl::FootprintAxes {
    bool point = true;  ///< a point sample: no subsamples
    Vec3d halfAxis[3];
    bool axisAligned = false;  ///< halfAxis[k] = halfSize[k]·e_k (a voxel): dots are products
    double halfSize[3] = {0, 0, 0};
    explicit FootprintAxes(const Footprint& fp) {
        point = fp.isPoint();
        for (int k = 0; k < 3; ++k) halfAxis[k] = fp.halfAxis[k];
        axisAligned = fp.halfAxis[0].y == 0 && fp.halfAxis[0].z == 0 && fp.halfAxis[1].x == 0 &&
                      fp.halfAxis[1].z == 0 && fp.halfAxis[2].x == 0 && fp.halfAxis[2].y == 0;
        for (int k = 0; k < 3; ++k) halfSize[k] = fp.halfAxis[k][k];
    }
    /// (v·halfAxis[0], v·halfAxis[1], v·halfAxis[2]).
    void project(const Vec3d& v, double out[3]) const {
        if (axisAligned) {
            out[0] = v.x * halfSize[0];
            out[1] = v.y * halfSize[1];
            out[2] = v.z * halfSize[2];
        } else {
            for (int k = 0; k < 3; ++k) out[k] = dot(v, halfAxis[k]);
        }
    }
};

/// Stage one's result for one point: where it sits in (t, θ0) and how those change.
struct WoodField::Impl::PointState {
    int column;
    double y;
    bool inside, pith;
    double t, meanR, rbY, theta0;
    Grain::Phase phase;
    Vec3d gradT, gradTheta0;
    /// The footprint's half-axes in (t, θ0, y) and their reach (zeros for a point sample, or at
    /// the pith): the rays and vessels are both looked up there.
    double axisT[3], axisTheta[3], axisY[3];
    Rays::Reach reach;
    bool area;  ///< anti-aliased over its footprint (set with the axes; false at the pith)
    /// What the knots make of it (set when the field has knots); t and θ0 above are then the
    /// knot's (its growth time, the streamline's θ0), tStem the stem's own growth time.
    KnotEffect knot;
    double tStem;
};

struct WoodField::Impl::RayList {
    double thetaMid = 0;  ///< the gather's reference angle
    bool wraps = false;   ///< a point and a ray may be more than half a turn apart (Rays::gather)
    std::vector<Rays::Ray> rays;
};

/// Grain::axial() of the last height met at one position along a block's inner axis: the
/// block's columns share their heights (compared bit for bit: the terms are a pure function of
/// y, for one field; scratch() clears it for another).
struct WoodField::Impl::AxialMemo {
    bool valid = false;
    double y = 0;
    Grain::Axial terms;
    const Grain::Axial& at(const Grain& grain, double yMm) {
        if (!valid || std::memcmp(&y, &yMm, sizeof y) != 0) {
            terms = grain.axial(yMm);
            y = yMm;
            valid = true;
        }
        return terms;
    }
};

struct WoodField::Impl::Scratch {
    Column columns[kBlockPoints];
    /// columns[i] holds columnAt(columnX[i], columnZ[i]) while i < validColumns: a block
    /// whose columns sit where the last block's did (the next leaf up, in a bake) reuses them
    /// (compared bit for bit: a column is a pure function of (x, z)).
    double columnX[kBlockPoints], columnZ[kBlockPoints];
    int validColumns = 0;
    uint64_t columnsOf = 0;  ///< the id of the field the memos belong to (the scratch is per thread)
    PointState points[kBlockPoints];
    int64_t outIndex[kBlockPoints];
    RayList rays;
    RayList columnRays;  ///< the rays one column of the block can reach
    int columnStart[kBlockPoints + 1];  ///< the block's columns: points [columnStart[c], columnStart[c + 1])
    double columnRef[kBlockPoints];     ///< the θ0 a column's window is relative to
    Window windows[kBlockPoints];       ///< each column's window (set when used)
    std::vector<uint32_t> columnVessels;  ///< the vessels one column of the block can reach
    Subsamples sub;
    FiberCells::Cache cells;  ///< consecutive points mostly share a fibre cell
    AxialMemo axial[kBlockDim];
};

WoodField::Impl::Impl(const LogConfig& config, std::optional<BoxMm> domain, double footprintMm)
    : mConfig(config),
      mRings(config.rings, config.seed),
      mShift(config.rings),
      mGrain(config.grain, config.rings.widthMm, mRings.tMax(), config.log.lengthMm, config.seed),
      mCells(config.fiber, config.seed),
      mProfile(config.rings, config.color, config.density),
      mVessels(config.vessels, mRings, ageRange(mRings, config, domain.value_or(logBounds(mRings, config))),
               config.seed, footprintMm),
      mRays(config.rays, mRings, config.seed),
      mId(nextId()) {
    if (!config.rings.latewoodFractions.empty())
        mProfile.setRingLatewood(mRings.latewoodStarts(config.rings.latewoodFractions));
    mMaxRadius = (1 + mRings.angularBound()) * mRings.meanRadius(mRings.years()) + mShift.bound();
    if (config.log.radiusMm) mMaxRadius = std::min(mMaxRadius, *config.log.radiusMm);
    if (config.knotsOn()) {
        // A branch is born at the pith, in the year the stem's pith at its height grew
        // (R̄(t) = τ y: zero without taper).
        const Rings& rings = mRings;
        mKnots = std::make_unique<Knots>(config.knots, config.seed, config.log.lengthMm, mMaxRadius,
                                         [&rings](double y) { return rings.meanGrowthTime(std::max(0.0, rings.taper() * y)); });
    }
}

WoodField::~WoodField() = default;

uint64_t WoodField::Impl::nextId() {
    static std::atomic<uint64_t> counter{0};
    return ++counter;  // never 0, the id of no field
}

BoxMm WoodField::logBounds(const Rings& rings, const LogConfig& config) {
    const double r = (1 + rings.angularBound()) * rings.meanRadius(rings.years()) + LayerShift::bound(config.rings);
    const double cap = config.log.radiusMm ? std::min(r, *config.log.radiusMm) : r;
    return {Vec3d{-cap, 0, -cap}, Vec3d{cap, config.log.lengthMm, cap}};
}

std::pair<double, double> WoodField::ageRange(const Rings& rings, const LogConfig& config, const BoxMm& d) {
    // Nearest and farthest distances of the box's xz rectangle from the pith line.
    const double nx = std::clamp(0.0, d.lo.x, d.hi.x), nz = std::clamp(0.0, d.lo.z, d.hi.z);
    const double shift = LayerShift::bound(config.rings), rMin = std::max(0.0, std::hypot(nx, nz) - shift);  // D moves layers
    const double rMax = std::hypot(std::max(std::fabs(d.lo.x), std::fabs(d.hi.x)), std::max(std::fabs(d.lo.z), std::fabs(d.hi.z))) + shift;
    const double tau = rings.taper();
    const double yLo = std::clamp(d.lo.y, 0.0, config.log.lengthMm), yHi = std::clamp(d.hi.y, 0.0, config.log.lengthMm);
    const double b = rings.angularBound();
    // R(t, θ) lies within (1 ± b)·R̄(t); a year of margin covers footprints reaching past the box.
    const double tLo = std::max(0.0, rings.meanGrowthTime((rMin + tau * yLo) / (1 + b)) - 1.0);
    const double tHi = std::min<double>(rings.years(), rings.meanGrowthTime((rMax + tau * yHi) / (1 - b)) + 1.0);
    return {tLo, std::max(tLo, tHi)};
}

double WoodField::Impl::barkRadius(double thetaRad, double yMm) const {
    const Rings::Angle a = mRings.angle(thetaRad);
    double r = mRings.radius(mRings.years(), a) + (mShift.on() ? mShift.at(thetaRad, yMm).dMm : 0.0);
    if (mConfig.log.radiusMm) r = std::min(r, *mConfig.log.radiusMm + mRings.taper() * yMm);
    return r - mRings.taper() * yMm;
}

size_t WoodField::Impl::memoryBytes() const { return mVessels.memoryBytes() + (size_t(8) << 20); }

double WoodField::estimateBytes(const LogConfig& config, std::optional<BoxMm> domain) {
    const Rings rings(config.rings, config.seed);
    const auto [lo, hi] = ageRange(rings, config, domain.value_or(logBounds(rings, config)));
    const double noise = 2.0 * sizeof(double) *
                         static_cast<double>(Grain::noiseKnots(config.grain, config.rings.widthMm, rings.tMax(),
                                                               config.log.lengthMm));
    return Vessels::estimateBytes(config.vessels, rings, lo, hi) + noise + double(8 << 20);
}

void WoodField::Impl::columnAt(double x, double z, Column& c) const {
    c.x = x;
    c.z = z;
    c.r = std::sqrt(x * x + z * z);
    c.pith = c.r < kPithMm;
    c.theta = c.pith ? 0.0 : wrapTwoPi(std::atan2(z, x));
    c.invR = c.pith ? 0.0 : 1.0 / c.r;
    c.angle = c.pith ? mRings.angle(0.0) : mRings.angle(c.theta, x * c.invR, z * c.invR);
    c.rHat = {c.angle.cosTheta, 0, c.angle.sinTheta};
    c.thetaHat = {-c.angle.sinTheta, 0, c.angle.cosTheta};
    c.barkNoTaperMm = mRings.radius(mRings.years(), c.angle);  // its own cache: t is far from the bark's
    c.cache = Rings::Cache{};
    c.knots.valid = false;
}

void WoodField::Impl::makeSubsamples(Subsamples& s) const {
    s.n = std::clamp(mConfig.bake.samples, 1, kMaxSubsamples);
    if (s.patternFor == s.n) return;
    s.patternFor = s.n;
    s.pattern.n = s.n;
    // A fixed low-discrepancy pattern (Roberts' R3 sequence) over [−1, 1]³: the same for every
    // sample, so results do not depend on order or threads. n = 1 is the centre.
    const double g = 1.2207440846057596;  // the real root of x⁴ = x + 1
    const double alpha[3] = {1 / g, 1 / (g * g), 1 / (g * g * g)};
    for (int i = 0; i < kMaxSubsamples; ++i)
        for (int k = 0; k < 3; ++k) {
            const double a = 0.5 + alpha[k] * i;
            s.pattern.a[k][i] = i < s.n ? 2.0 * (a - std::floor(a)) - 1.0 : 0.0;
        }
}

void WoodField::Impl::locate(Column& c, double y, const Grain::Axial& axial, bool wantGradients, PointState& p) const {
    locateStem(c, y, axial, wantGradients, p);
    if (!mKnots) return;
    p.knot = KnotEffect{};
    if (!p.inside || p.pith) return;
    mKnots->column(c.r, c.theta, y, c.knots);
    p.knot = mKnots->at(c.knots, y, p.t, p.phase.dPhiDy, p.rbY);
    if (!p.knot.touched) return;
    p.tStem = p.t;
    p.t = p.knot.age;
    if (p.knot.theta0Shift != 0) p.theta0 = wrapTwoPi(p.theta0 + p.knot.theta0Shift);
}

void WoodField::Impl::locateStem(Column& c, double y, const Grain::Axial& axial, bool wantGradients, PointState& p) const {
    const double tau = mRings.taper();
    const LayerShift::Value shift = mShift.on() ? mShift.at(c.theta, y) : LayerShift::Value{};
    double bark = c.barkNoTaperMm + shift.dMm;
    if (mConfig.log.radiusMm) bark = std::min(bark, *mConfig.log.radiusMm + tau * y);
    p.y = y;
    p.inside = y >= 0 && y <= mConfig.log.lengthMm && c.r <= bark - tau * y;
    if (!p.inside) return;

    // Growth time: R(t, θ) − τy + D(θ, y) = r (docs/model.md eq. 11, "Deformed layers"), by the monotone search.
    const double t = mRings.growthTime(mShift.on() ? std::max(0.0, c.r + tau * y - shift.dMm) : c.r + tau * y, c.angle, c.cache);
    p.t = t;
    const Rings::Mean mean = mRings.meanRadiusAndWidth(t);
    p.meanR = mean.radiusMm;
    p.rbY = p.meanR - tau * y + shift.dMm;  // R̄(t, y), the layer's mean radius here
    p.phase = mGrain.phase(t, y, axial);
    p.pith = c.pith || p.rbY < kPithMm;
    // eq. 3 with the layer's mean radius at this height.
    const double invRb = p.pith ? 0.0 : 1.0 / p.rbY;
    p.theta0 = p.pith ? 0.0 : wrapTwoPi(c.theta - p.phase.phiMm * invRb);
    p.gradT = p.gradTheta0 = Vec3d{};
    if (!wantGradients || p.pith) return;
    const Rings::Layer L = mRings.layer(t, c.angle, c.cache);
    const double inv = 1.0 / L.dRdt;
    p.gradT = c.rHat * inv + c.thetaHat * (-(L.dRdTheta + shift.dTheta) * inv * c.invR) + Vec3d{0, (tau - shift.dY) * inv, 0};
    const double phiOverRb2 = p.phase.phiMm * invRb * invRb;
    const double dTheta0dt = -p.phase.dPhiDt * invRb + phiOverRb2 * mean.widthMm;
    const double dTheta0dy = -p.phase.dPhiDy * invRb - phiOverRb2 * (tau - shift.dY);
    p.gradTheta0 = c.thetaHat * (c.invR * (1 + phiOverRb2 * shift.dTheta)) + p.gradT * dTheta0dt + Vec3d{0, dTheta0dy, 0};
}

void WoodField::Impl::window(const PointState* points, int count, double thetaRef,
                       Window& w) {
    w = Window{};
    for (int i = 0; i < count; ++i) {
        const PointState& p = points[i];
        if (!p.inside) continue;
        w.any = true;
        const Rays::Reach& reach = p.reach;
        const double d = wrapPi(p.theta0 - thetaRef);  // as attributes() passes it to the rays
        w.tLo = std::min(w.tLo, p.t - reach.dt);
        w.tHi = std::max(w.tHi, p.t + reach.dt);
        w.dLo = std::min(w.dLo, d - reach.dTheta);
        w.dHi = std::max(w.dHi, d + reach.dTheta);
        w.yLo = std::min(w.yLo, p.y - reach.dy);
        w.yHi = std::max(w.yHi, p.y + reach.dy);
        w.rMin = std::min(w.rMin, p.meanR);
    }
}

void WoodField::Impl::vesselsNear(const Window& w, double thetaRef, std::vector<uint32_t>& out) const {
    out.clear();
    if (!w.any) return;
    // Each point's own window, t ± reach and θ0 ± reach, lies in this one; 1e-9 more on every
    // side absorbs the rounding of the difference to thetaRef and of the centre.
    constexpr double eps = 1e-9;
    mVessels.near(w.tLo - eps, w.tHi + eps, thetaRef + 0.5 * (w.dLo + w.dHi), 0.5 * (w.dHi - w.dLo) + eps, out);
}

void WoodField::Impl::knotAttributes(const PointState& p, WoodSample& s) const {
    const KnotParams& k = mKnots->params();
    const bool live = p.knot.state == KnotState::Live;
    s.knot = live ? 1 : 2;
    s.fiber = p.knot.axis;
    // The knot's material axes: L along the branch, R away from its axis (its own rings).
    if (p.knot.gradAge != Vec3d{}) s.gradAge = p.knot.gradAge;
    s.latewood = mProfile.latewood(p.t);
    s.ringReflectance = mProfile.ringReflectance(s.latewood);
    s.fiberShift = s.ray = s.vessel = 0;
    // Knot wood: the branch's rings in the stem's colours, darker (live) or darker still (dead),
    // the bark ring's own albedo; the reflectance scaled as the colour is; denser.
    const Rgb base = mProfile.baseColor(s.latewood, mProfile.heartwood(p.tStem));
    const Rgb& factor = live ? k.liveRgb : k.deadRgb;
    double sumBase = 0, sum = 0;
    for (int i = 0; i < 3; ++i) {
        s.color[i] = std::clamp(p.knot.bark ? k.barkRgb[i] : base[i] * factor[i], 0.0, 1.0);
        sumBase += base[i];
        sum += s.color[i];
    }
    s.reflectance = std::clamp(s.ringReflectance * (sumBase > 0 ? sum / sumBase : 1.0), 0.0, 1.0);
    s.densityGcm3 = mProfile.densityGcm3(s.latewood) * k.densityFactor;
}

void WoodField::Impl::attributes(const PointState& p, const Subsamples& sub, const RayList& rays,
                           const std::vector<uint32_t>* vessels, FiberCells::Cache& cells, WoodSample& s) const {
    s.inside = p.inside;
    if (!p.inside) return;
    s.knot = 0;
    const double t = p.t;
    s.ageYears = t;
    s.theta0Rad = p.theta0;
    s.meanRadiusMm = p.meanR;
    s.grainSlope = p.phase.dPhiDy;
    s.gradAge = p.gradT;
    s.gradTheta0 = p.gradTheta0;
    // The fibre keeps t and θ0 constant: its direction is ∇t × ∇θ0, oriented up the tree.
    Vec3d fiber{0, 1, 0};
    if (!p.pith) {
        Vec3d d = normalize(cross(p.gradT, p.gradTheta0));
        if (d.y < 0) d = -d;
        if (d != Vec3d{}) fiber = d;
    }
    if (mKnots && p.knot.touched) {
        if (p.knot.state != KnotState::Clear) {
            s.ageYears = p.t;
            s.theta0Rad = p.theta0;
            knotAttributes(p, s);
            return;
        }
        // Round a knot: the fibre turned within the growth layer (about ∇t), so it stays in it.
        if (p.knot.turn != 0 && !p.pith && p.gradT != Vec3d{}) {
            const Vec3d n = normalize(p.gradT);
            Vec3d f = normalize(fiber * std::cos(p.knot.turn) + cross(n, fiber) * std::sin(p.knot.turn));
            if (f.y < 0) f = -f;
            if (f != Vec3d{}) fiber = f;
        }
    }
    s.fiber = fiber;
    const bool footprint = p.area;  // (then p's axes are set)

    // Ring profile and the fibre cell's brightness shift (§6).
    s.latewood = mProfile.latewood(t);
    s.ringReflectance = mProfile.ringReflectance(s.latewood);
    s.fiberShift = mCells.shift(p.meanR, p.theta0, p.y, cells);
    double refl = std::clamp(s.ringReflectance + s.fiberShift, 0.0, 1.0);

    const SubsamplePattern& pattern = footprint ? sub.pattern : kPointPattern;

    // Rays: occupancy over the footprint, linearised in (t, θ0, y).
    s.ray = 0;
    if (mRays.enabled()) {
        s.ray = Rays::occupancy(rays.rays.data(), static_cast<int>(rays.rays.size()), rays.wraps, t,
                                wrapPi(p.theta0 - rays.thetaMid), p.y, p.meanR, p.axisT, p.axisTheta, p.axisY,
                                pattern, p.reach);
        refl += (mConfig.rays.reflectance - refl) * s.ray;
    }

    // Vessels: looked up by the end-face coordinates (t, θ0) of the fibre through the point.
    s.vessel = 0;
    if (mVessels.enabled()) {
        // Among the vessels near the point's column, if given: the same number.
        s.vessel = vessels ? mVessels.occupancy(vessels->data(), static_cast<int>(vessels->size()), t, p.theta0,
                                                p.axisT, p.axisTheta, p.reach.dt, p.reach.dTheta, pattern)
                           : mVessels.occupancy(t, p.theta0, p.axisT, p.axisTheta, pattern);
        refl += (mConfig.vessels.reflectance - refl) * s.vessel;
    }
    s.reflectance = refl;

    // Colour: the ring's albedo, scaled by how the shift, rays and vessels changed the reflectance.
    const Rgb base = mProfile.baseColor(s.latewood, mProfile.heartwood(t));
    const double scale = refl / s.ringReflectance;
    for (int i = 0; i < 3; ++i) s.color[i] = std::clamp(base[i] * scale, 0.0, 1.0);
    s.densityGcm3 = mProfile.densityGcm3(s.latewood) * (1.0 - s.vessel);
}

void WoodField::Impl::projectFootprint(const FootprintAxes& axes, PointState& p) {
    for (int k = 0; k < 3; ++k) p.axisT[k] = p.axisTheta[k] = p.axisY[k] = 0;
    p.reach = Rays::Reach{0, 0, 0};
    p.area = p.inside && !axes.point && !p.pith;  // (sub.n >= 1: makeSubsamples)
    if (!p.area) return;
    axes.project(p.gradT, p.axisT);
    axes.project(p.gradTheta0, p.axisTheta);
    axes.project(Vec3d{0, 1, 0}, p.axisY);
    for (int k = 0; k < 3; ++k) {
        p.reach.dt += std::fabs(p.axisT[k]);
        p.reach.dTheta += std::fabs(p.axisTheta[k]);
        p.reach.dy += std::fabs(p.axisY[k]);
    }
}

void WoodField::Impl::selectRays(const Window& w, const RayList& block, RayList& out) const {
    out.thetaMid = block.thetaMid;
    out.wraps = block.wraps;
    out.rays.clear();
    if (block.rays.empty()) return;
    // The points' range in (t, θ0 relative to the block's centre, y), each widened by its reach.
    if (w.any) Rays::select(block.rays, block.wraps, w.tLo, w.tHi, w.dLo, w.dHi, w.yLo, w.yHi, w.rMin, out.rays);
}

bool WoodField::Impl::firstTheta0(const PointState* points, int count, double& theta0) {
    for (int i = 0; i < count; ++i)
        if (points[i].inside) {
            theta0 = points[i].theta0;
            return true;
        }
    return false;
}

void WoodField::Impl::gatherRays(const Window& w, double thetaMid, RayList& list) const {
    // The angles within max(dHi, −dLo) = max |θ0 − thetaMid| + reach.
    list.thetaMid = thetaMid;
    list.wraps = mRays.gather(w.tLo, w.tHi, thetaMid, std::max(w.dHi, -w.dLo), w.yLo, w.yHi, w.rMin, list.rays);
}

FieldOutputs& FieldOutputs::add(const Attribute& attribute, float* data) {
    if (count == kMaxAttributes) throw std::logic_error("FieldOutputs: more than 16 attributes asked for");
    outputs[count++] = {&attribute, data};
    const int kind = (attribute.components() == 3 ? kThree : kOne) + (attribute.clamp01 ? 1 : 0);
    mStore[kind][mStoreCount[kind]++] = {data, attribute.sampleOffset};
    return *this;
}

float* FieldOutputs::find(const Attribute& attribute) const {
    for (int i = 0; i < count; ++i)
        if (outputs[i].attribute == &attribute) return outputs[i].data;
    return nullptr;
}

bool FieldOutputs::needsGradients() const {
    for (int i = 0; i < count; ++i)
        if (outputs[i].attribute->needsGradients) return true;
    return false;
}

WoodField::Impl::Scratch& WoodField::Impl::scratch() const {
    static thread_local std::unique_ptr<Scratch> tls;
    if (!tls) tls = std::make_unique<Scratch>();
    Scratch& sc = *tls;
    if (sc.columnsOf != mId) {
        // Every memo is a pure function of its key for one field; another field's are not ours.
        sc.validColumns = 0;
        for (AxialMemo& m : sc.axial) m.valid = false;
        sc.cells = FiberCells::Cache{};
        sc.columnsOf = mId;
    }
    makeSubsamples(sc.sub);
    return sc;
}

void WoodField::Impl::keptColumn(Scratch& sc, int slot, double x, double z) const {
    if (slot < sc.validColumns && std::memcmp(&sc.columnX[slot], &x, sizeof(double)) == 0 &&
        std::memcmp(&sc.columnZ[slot], &z, sizeof(double)) == 0)
        return;
    columnAt(x, z, sc.columns[slot]);
    sc.columnX[slot] = x;
    sc.columnZ[slot] = z;
    sc.validColumns = std::max(sc.validColumns, slot + 1);
}

void WoodField::Impl::finishBlock(Scratch& sc, int np, const FieldOutputs* out, WoodSample* keep) const {
    // Stage two: each column's window in (t, θ0, y), relative to the block's ray reference (the
    // first point inside; without rays, the column's own first point), and the rays near the
    // block, once: the block's window is their union.
    double blockRef = 0;
    const bool rays = mRays.enabled() && firstTheta0(sc.points, np, blockRef);
    int columns = 0;
    Window blockWindow;
    for (int i = 0; i < np; ++columns) {
        int end = i + 1;
        while (end < np && sc.points[end].column == sc.points[i].column) ++end;
        sc.columnStart[columns] = i;
        sc.columnRef[columns] = blockRef;
        if (!mRays.enabled()) firstTheta0(sc.points + i, end - i, sc.columnRef[columns]);
        // (Every column stage three may look at: selection and vessel test need two points.)
        if (rays || (end - i > 1 && (mRays.enabled() || mVessels.enabled()))) {
            Window& w = sc.windows[columns];
            window(sc.points + i, end - i, sc.columnRef[columns], w);
            if (rays) blockWindow.add(w);
        }
        i = end;
    }
    sc.columnStart[columns] = np;
    sc.rays.rays.clear();
    sc.rays.thetaMid = 0;
    sc.rays.wraps = false;
    if (rays) gatherRays(blockWindow, blockRef, sc.rays);
    // Stage three: the attributes, a column at a time. A column's points see only a few of the
    // block's rays (a block is 8 columns wide in θ): select those once.
    WoodSample s;
    for (int c = 0; c < columns; ++c) {
        int i = sc.columnStart[c];
        const int end = sc.columnStart[c + 1];
        const bool select = end - i > 1 && mRays.enabled();
        const bool vesselTest = end - i > 1 && mVessels.enabled();
        const Window& w = sc.windows[c];
        if (select) selectRays(w, sc.rays, sc.columnRays);
        // The vessels near the column, once (most columns of ring-porous wood have none).
        if (vesselTest) vesselsNear(w, sc.columnRef[c], sc.columnVessels);
        for (; i < end; ++i) {
            // attributes() sets every field store() reads for a point inside.
            attributes(sc.points[i], sc.sub, select ? sc.columnRays : sc.rays,
                       vesselTest ? &sc.columnVessels : nullptr, sc.cells, s);
            if (keep) *keep = s;
            else store(s, sc.outIndex[i], *out);
        }
    }
}

WoodSample WoodField::Impl::sample(const Vec3d& pLog, const Footprint& footprint) const {
    // A block of one point, in this thread's scratch (its column slot 0 is rewritten, memo and all).
    Scratch& sc = scratch();
    columnAt(pLog.x, pLog.z, sc.columns[0]);
    sc.columnX[0] = pLog.x;
    sc.columnZ[0] = pLog.z;
    sc.validColumns = std::max(sc.validColumns, 1);
    PointState& p = sc.points[0];
    p.column = 0;
    locate(sc.columns[0], pLog.y, mGrain.axial(pLog.y), true, p);
    projectFootprint(FootprintAxes(footprint), p);
    WoodSample out;
    finishBlock(sc, 1, nullptr, &out);
    return out;
}

void WoodField::Impl::sample(const Lattice& lat, const Footprint& footprint, const FieldOutputs& out) const {
    Scratch& sc = scratch();
    const FootprintAxes axes(footprint);
    const bool wantGradients = out.needsGradients() || (!footprint.isPoint() && (mVessels.enabled() || mRays.enabled()));
    // Iterate the axis along the tree axis innermost (if there is one): its points share r, θ.
    int inner = -1;
    for (int k = 0; k < 3; ++k)
        if (lat.count[k] > 1 && lat.step[k].x == 0 && lat.step[k].z == 0 &&
            (inner < 0 || lat.count[k] > lat.count[inner]))
            inner = k;
    if (inner < 0) inner = 2;
    const int a = (inner + 1) % 3, b = (inner + 2) % 3;
    // Then every point of a column has the same x and z, bit for bit (the inner step adds zeros).
    const bool shareColumn = lat.step[inner].x == 0 && lat.step[inner].z == 0;

    int ijk[3];
    for (int a0 = 0; a0 < lat.count[a]; a0 += kBlockDim)
        for (int b0 = 0; b0 < lat.count[b]; b0 += kBlockDim)
            for (int i0 = 0; i0 < lat.count[inner]; i0 += kBlockDim) {
                const int a1 = std::min(lat.count[a], a0 + kBlockDim), b1 = std::min(lat.count[b], b0 + kBlockDim),
                          i1 = std::min(lat.count[inner], i0 + kBlockDim);
                // Stage one: locate every point of the block.
                int np = 0, nc = 0;
                for (int ia = a0; ia < a1; ++ia)
                    for (int ib = b0; ib < b1; ++ib) {
                        ijk[a] = ia;
                        ijk[b] = ib;
                        if (shareColumn) {
                            ijk[inner] = i0;
                            const Vec3d base = lat.point(ijk[0], ijk[1], ijk[2]);
                            keptColumn(sc, nc++, base.x, base.z);
                        }
                        for (int ii = i0; ii < i1; ++ii) {
                            ijk[inner] = ii;
                            const Vec3d p = lat.point(ijk[0], ijk[1], ijk[2]);
                            if (!shareColumn) {
                                columnAt(p.x, p.z, sc.columns[nc++]);
                                sc.validColumns = 0;  // not kept: the slots now hold other points' columns
                            }
                            PointState& ps = sc.points[np];
                            ps.column = nc - 1;
                            locate(sc.columns[nc - 1], p.y, sc.axial[ii - i0].at(mGrain, p.y), wantGradients, ps);
                            projectFootprint(axes, ps);
                            sc.outIndex[np] = ijk[0] * lat.stride[0] + ijk[1] * lat.stride[1] + ijk[2] * lat.stride[2];
                            ++np;
                        }
                    }
                finishBlock(sc, np, &out, nullptr);
            }
}

void WoodField::Impl::sample(const Vec3d* points, const Footprint* footprints, size_t count, const FieldOutputs& out) const {
    Scratch& sc = scratch();
    const FootprintAxes pointAxes{Footprint{}};
    const bool effects = mVessels.enabled() || mRays.enabled();
    const bool gradients = out.needsGradients();
    for (size_t start = 0; start < count;) {
        // A block: up to kBlockPoints points in up to kListColumns columns, a column being a run
        // of consecutive points with the same x and z (bit for bit), which share r, θ and the
        // ring rows of their direction; and no point farther than `reach` from the first along
        // any axis, so that scattered points do not gather the rays and vessels of half the log.
        const Vec3d first = points[start];
        double edge = 0;
        if (footprints)
            for (const Vec3d& h : footprints[start].halfAxis) edge = std::max(edge, 2 * length(h));
        const double reach = std::max(kListBlockMm, kListBlockFootprints * edge);
        int np = 0, nc = 0, run = 0;
        while (start + np < count && np < kBlockPoints) {
            const Vec3d& p = points[start + np];
            if (!(std::fabs(p.x - first.x) <= reach && std::fabs(p.y - first.y) <= reach &&
                  std::fabs(p.z - first.z) <= reach) &&
                np > 0)
                break;
            if (nc == 0 || std::memcmp(&sc.columnX[nc - 1], &p.x, sizeof(double)) != 0 ||
                std::memcmp(&sc.columnZ[nc - 1], &p.z, sizeof(double)) != 0) {
                if (nc == kListColumns) break;
                keptColumn(sc, nc++, p.x, p.z);  // (slots [0, nc) hold this block's columns)
                run = 0;
            }
            const Footprint* fp = footprints ? &footprints[start + np] : nullptr;
            const FootprintAxes axes = fp ? FootprintAxes(*fp) : pointAxes;
            PointState& ps = sc.points[np];
            ps.column = nc - 1;
            locate(sc.columns[nc - 1], p.y, sc.axial[run % kBlockDim].at(mGrain, p.y),
                   gradients || (!axes.point && effects), ps);
            projectFootprint(axes, ps);
            sc.outIndex[np] = static_cast<int64_t>(start) + np;
            ++np;
            ++run;
        }
        finishBlock(sc, np, &out, nullptr);
        start += static_cast<size_t>(np);
    }
}

void WoodField::Impl::store(const WoodSample& s, int64_t o, const FieldOutputs& out) {
    using F = FieldOutputs;
    if (out.inside) out.inside[o] = s.inside ? 1 : 0;
    if (!s.inside) {
        for (int kind : {F::kOne, F::kOneClamped})
            for (int i = 0; i < out.mStoreCount[kind]; ++i) out.mStore[kind][i].data[o] = 0.0f;
        for (int kind : {F::kThree, F::kThreeClamped})
            for (int i = 0; i < out.mStoreCount[kind]; ++i) {
                float* dst = out.mStore[kind][i].data + 3 * o;
                dst[0] = dst[1] = dst[2] = 0.0f;
            }
        return;
    }
    // As Attribute::value(), inline: the double(s) at each output's offset, (clamped and) rounded.
    const char* base = reinterpret_cast<const char*>(&s);
    auto at = [&](const F::Store& q) { return reinterpret_cast<const double*>(base + q.sampleOffset); };
    for (int i = 0; i < out.mStoreCount[F::kOne]; ++i) {
        const F::Store& q = out.mStore[F::kOne][i];
        q.data[o] = static_cast<float>(*at(q));
    }
    for (int i = 0; i < out.mStoreCount[F::kOneClamped]; ++i) {
        const F::Store& q = out.mStore[F::kOneClamped][i];
        q.data[o] = clamp01f(*at(q));
    }
    for (int i = 0; i < out.mStoreCount[F::kThree]; ++i) {
        const F::Store& q = out.mStore[F::kThree][i];
        const double* v = at(q);
        float* dst = q.data + 3 * o;
        for (int c = 0; c < 3; ++c) dst[c] = static_cast<float>(v[c]);
    }
    for (int i = 0; i < out.mStoreCount[F::kThreeClamped]; ++i) {
        const F::Store& q = out.mStore[F::kThreeClamped][i];
        const double* v = at(q);
        float* dst = q.data + 3 * o;
        for (int c = 0; c < 3; ++c) dst[c] = clamp01f(v[c]);
    }
}

WoodField::WoodField(const LogConfig& config, std::optional<BoxMm> domain, double footprintMm)
    : mImpl(std::make_unique<Impl>(config, domain, footprintMm)) {}
WoodField::WoodField(WoodField&&) noexcept = default;
WoodField& WoodField::operator=(WoodField&&) noexcept = default;
const LogConfig& WoodField::config() const { return mImpl->mConfig; }
const Rings& WoodField::rings() const { return mImpl->mRings; }
const Grain& WoodField::grain() const { return mImpl->mGrain; }
const Vessels& WoodField::vessels() const { return mImpl->mVessels; }
const Knots* WoodField::knots() const { return mImpl->mKnots.get(); }
double WoodField::maxRadius() const { return mImpl->mMaxRadius; }
double WoodField::barkRadius(double thetaRad, double yMm) const { return mImpl->barkRadius(thetaRad, yMm); }
size_t WoodField::memoryBytes() const { return mImpl->memoryBytes(); }
WoodSample WoodField::sample(const Vec3d& pLog, const Footprint& footprint) const { return mImpl->sample(pLog, footprint); }
void WoodField::sample(const Lattice& lattice, const Footprint& footprint, const FieldOutputs& out) const {
    mImpl->sample(lattice, footprint, out);
}
void WoodField::sample(const Vec3d* pointsLog, const Footprint* footprints, size_t count, const FieldOutputs& out) const {
    mImpl->sample(pointsLog, footprints, count, out);
}

}  // namespace xylo
