// The typed description of one log: every key of the TOML config, with its default in one place.
//
// Effects (spiral, wavy, interlocked, noise, fluctuation, eccentricity, width jitter, juvenile
// trend, taper, brightness shift, vessels, rays) are off unless the config turns them on;
// structural values (years, widths, length, reflectances, colours, densities, voxel size,
// sapwood) have wood-like defaults. Lengths are millimetres, angles radians unless the name
// says otherwise, colours linear RGB.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "xylo/core/part_placement.h"

namespace xylo {

inline constexpr int kSchemaVersion = 1;

struct LogParams {
    double lengthMm = 1000.0;            ///< log length along the tree axis, y in [0, lengthMm]
    std::optional<double> radiusMm;      ///< caps the radius the rings give (a turned log)
};

struct RingsParams {
    int years = 60;                      ///< rings from the pith to the bark
    double widthMm = 2.5;                ///< mean ring width, mm per year
    double widthJitter = 0.0;            ///< year-to-year relative variation of the width, in [0, 1)
    double juvenile = 0.0;               ///< relative extra width at the pith (> −1), decaying ...
    double juvenileYears = 0.0;          ///< ... with this e-folding time in years (required with juvenile)
    double fluctuation = 0.0;            ///< ε_max: bound of the direction-dependent growth (§4.4)
    double fluctuationYears = 0.0;       ///< correlation time of the fluctuation (required with it)
    int fluctuationHarmonics = 8;        ///< angular harmonics of the fluctuation (1/k spectrum)
    double eccentricity = 0.0;           ///< e: wider rings toward one side, e cos(θ − θe)
    double eccentricityAzimuthDeg = 0.0; ///< θe in degrees
    double latewoodFraction = 0.3;       ///< fraction of the year that is latewood
    double transition = 0.15;            ///< width of the earlywood→latewood step, fraction of a year
    double earlywoodReflectance = 0.72;
    double latewoodReflectance = 0.42;
    double taperMmPerM = 0.0;            ///< radius lost per metre of height
    int sapwoodYears = 12;               ///< outermost rings that are sapwood
    double heartwoodTransitionYears = 0.5; ///< width of the heartwood/sapwood boundary
    /// Measured rings (`widths_mm`, or read from `series`): each ring's width from the pith out,
    /// mm; empty: the widths come from width_mm, width_jitter and juvenile. `years` is their count
    /// and widthMm their mean.
    std::vector<double> widthsMm;
    /// Each ring's latewood fraction (of its width), from earlywood and latewood widths; empty:
    /// latewoodFraction for every ring.
    std::vector<double> latewoodFractions;
    int firstYear = 0;                   ///< the calendar year of the first ring (for messages)
    std::string seriesSource;            ///< where the widths came from (file, core, years)
    /// The growth layers' smooth deformation D(θ, y) (docs/model.md "Deformed layers"): every
    /// layer lies D farther out. Control values of a uniform cubic B-spline, row-major
    /// [y][θ], `deformationColumns` per row, spanning θ ∈ deformationThetaDeg and y ∈
    /// deformationYMm (clamped beyond). Empty: no deformation.
    std::vector<double> deformationMm;
    int deformationColumns = 0;
    std::array<double, 2> deformationThetaDeg{0, 0};
    std::array<double, 2> deformationYMm{0, 0};
    bool deformed() const { return !deformationMm.empty(); }
};

struct WavyParams {
    double amplitude = 0.0;     ///< A: the largest grain slope (dimensionless)
    double wavelengthMm = 0.0;  ///< L: the period along the tree axis (required with A)
    double phase = 0.0;         ///< radians
};

struct InterlockedParams {
    double amplitude = 0.0;     ///< B: largest slope of the reversing spiral
    double periodYears = 0.0;   ///< P: period in growth time (required with B)
    double phase = 0.0;
};

struct GrainNoiseParams {
    double max = 0.0;           ///< Δg_max: bound of the fractal fluctuation of the slope
    double scaleMm = 0.0;       ///< its largest feature size along y (required with max)
    int octaves = 4;
};

struct GrainParams {
    double spiral = 0.0;        ///< g1: spiral grain slope
    double spiralPerYear = 0.0; ///< its change per year of growth time
    WavyParams wavy;
    InterlockedParams interlocked;
    GrainNoiseParams noise;
};

struct FiberParams {
    double shift = 0.0;         ///< bound of the per-cell brightness shift (paper: up to 0.4)
    double cellMm = 0.0;        ///< fibre cell size on the end face (required with shift)
    double lengthMm = 0.0;      ///< fibre length along y; 0 = the paper's infinite fibres
};

using Rgb = std::array<double, 3>;

enum class KnotPlacement { None, Whorls, Scattered };

/// One branch of an explicit list (`[[knots.branch]]`); unset values take the [knots] table's.
struct KnotBranchParams {
    double yMm = 0;                          ///< height where it leaves the pith
    double azimuthDeg = 0;                   ///< θ0 there, degrees from +x toward +z
    std::optional<double> rise, slope, twist, radiusPerYearMm, lifeYears, occlusionYears, lengthMm;
    bool operator==(const KnotBranchParams& o) const {
        return yMm == o.yMm && azimuthDeg == o.azimuthDeg && rise == o.rise && slope == o.slope && twist == o.twist &&
               radiusPerYearMm == o.radiusPerYearMm && lifeYears == o.lifeYears && occlusionYears == o.occlusionYears &&
               lengthMm == o.lengthMm;
    }
};

/// Knots (docs/knots.md): branches from the pith, placed in whorls or scattered from the seed,
/// or listed. Off unless `placement` is not "none" or a branch is listed.
struct KnotParams {
    KnotPlacement placement = KnotPlacement::None;
    double whorlSpacingMm = 0;       ///< whorls: the height of an annual shoot (required with whorls)
    int perWhorl = 4;                ///< whorls: branches per whorl
    double perM = 0;                 ///< scattered: branches per metre of log (required with scattered)
    double heightJitterMm = 0;       ///< each placed branch's height varies by ± this
    double azimuthJitterDeg = 15;    ///< whorls: each branch's azimuth varies by ± this
    double rise = 2.0;               ///< D of y(r) = y0 + D √r + E r (mm^½)
    double slope = 0.3;              ///< E
    double twist = 0.0;              ///< G of θ(r) = θ0 + G ln(1 + r / 1 mm)
    double radiusPerYearMm = 0.5;    ///< ρ_rate
    double lifeYears = 15;           ///< t_death − t0
    double occlusionYears = 4;       ///< t_over − t_death
    std::optional<double> lengthMm;  ///< r_end; unset: to the bark
    double vary = 0.0;               ///< placed branches' relative variation of rise, slope, rate and life
    double barkMm = 0.4;             ///< a dead knot's bark ring
    double flowReach = 4.0;          ///< flow-grain cut-off, in knot radii (k)
    double blendYears = 0.5;         ///< smooth-minimum width joining stem and branch growth times (live knots)
    double densityFactor = 1.6;      ///< knot wood's density over the stem wood's
    Rgb liveRgb{0.80, 0.62, 0.50};   ///< multiplies the ring colour in a live knot
    Rgb deadRgb{0.55, 0.40, 0.30};   ///< multiplies it in a dead knot
    Rgb barkRgb{0.10, 0.07, 0.05};   ///< the bark ring's albedo
    std::vector<KnotBranchParams> branches;  ///< `[[knots.branch]]`, in the file's order

    bool on() const { return placement != KnotPlacement::None || !branches.empty(); }
};

enum class VesselKind { None, Diffuse, Ring, SemiRing };

struct VesselParams {
    VesselKind kind = VesselKind::None;
    double densityPerMm2 = 0.0;          ///< diffuse (and semi-ring earlywood) vessels per mm² of end face
    double perMm = 0.0;                  ///< ring-porous vessels per mm of ring circumference
    double radiusMm = 0.0;               ///< mean radius (required with vessels)
    double radiusSdMm = 0.0;             ///< spread of the radius
    double band = 0.0;                   ///< ring-porous: fraction of the year the row spans
    double jitter = 0.0;                 ///< ring-porous: angular jitter, fraction of the spacing
    double latewoodRadiusMm = 0.0;       ///< semi-ring: diffuse radius at the end of the year
    double latewoodDensityPerMm2 = 0.0;  ///< semi-ring: diffuse density at the end of the year
    double reflectance = 0.12;           ///< reflectance seen inside a vessel (a dark pore)
};

struct RayParams {
    double densityPerMm2 = 0.0;  ///< rays crossing one mm² of a tangential face
    double widthMm = 0.0;        ///< tangential width (required with rays)
    double heightMm = 0.0;       ///< axial height (required with rays)
    double lengthYears = 0.0;    ///< radial extent in growth time (required with rays)
    double reflectance = 0.85;   ///< rays are lighter and glossier than the fibres
};


struct ColorParams {
    Rgb earlywoodRgb{0.62, 0.42, 0.24};
    Rgb latewoodRgb{0.40, 0.24, 0.12};
    Rgb heartwoodRgb{0.80, 0.66, 0.52};  ///< multiplies the colour inside the heartwood
};

struct DensityParams {
    double earlywoodGcm3 = 0.42;
    double latewoodGcm3 = 0.82;
};

/// Orthotropic elastic constants of clear wood at 12 % moisture content, for the finite-element
/// output (fe/fe_mesh.h): material axes L (along the fibre), R (normal to the growth layer), T
/// (L × R). Poisson ratios in the Wood Handbook's convention ν_ij = −ε_j/ε_i under stress along i
/// (CalculiX's ν12, ν13, ν23 with 1 = L, 2 = R, 3 = T). Defaults: yellow birch (Betula
/// alleghaniensis), USDA FPL Wood Handbook FPL-GTR-282 (2021) Tables 5-1 and 5-2 with
/// E_L = 1.1 × the bending MOE of Table 5-3a (docs/species-sources.md, source [S1]).
struct ElasticParams {
    double eLMpa = 15290.0;
    double eRMpa = 1193.0;
    double eTMpa = 764.0;
    double gLRMpa = 1131.0;
    double gLTMpa = 1040.0;
    double gRTMpa = 260.0;
    double nuLR = 0.426;
    double nuLT = 0.451;
    double nuRT = 0.697;
    /// [xylo] When true every modulus is multiplied by ρ/ρ̄: the element's density (at its
    /// centroid) over the config's mean density ρ̄ = (1 − f)·ρ_earlywood + f·ρ_latewood, f the
    /// latewood fraction (modulus proportional to density). Poisson ratios are kept.
    bool scaleWithDensity = false;
};

struct Attribute;  // a row of the table of the field's attributes (attributes.h)

struct BakeParams {
    double voxelMm = 1.0;
    std::optional<std::array<double, 6>> regionMm;  ///< x0, y0, z0, x1, y1, z1 in the log frame
    std::vector<const Attribute*> grids;            ///< rows of attributeTable(); empty: every grid whose effect is on
    /// Save float grids as half where their attribute allows it; unset: the command's default
    /// (a bake's false, a cut's true).
    std::optional<bool> half;
    int samples = 8;                                ///< subsamples per voxel for vessel and ray occupancy
};

/// A block of wood the config's log holds (a photographed cube, `xylo fit --block`): its size
/// and where it lies in the log. The block's frame is in mm, centred on the block, its axes
/// along its edges (docs/model.md "Blocks"); `xylo slice --frame block` and `xylo bake --frame
/// block` take coordinates in it.
struct BlockParams {
    std::optional<std::array<double, 3>> sizeMm;     ///< W, H, D along the block's x, y, z
    /// The 4×4 map from the block's frame to the log's, row-major (cutlist.json's placements'
    /// form): a proper rotation and a translation, last row 0 0 0 1.
    std::optional<std::array<double, 16>> placement;
    bool on() const { return sizeMm.has_value(); }
};

struct LogConfig {
    int schema = kSchemaVersion;
    uint64_t seed = 1;
    std::string species;  ///< the preset it was grown from (configs/species), or empty
    LogParams log;
    RingsParams rings;
    GrainParams grain;
    FiberParams fiber;
    VesselParams vessels;
    RayParams rays;
    ColorParams color;
    DensityParams density;
    ElasticParams elastic;
    KnotParams knots;
    BakeParams bake;
    BlockParams block;

    bool raysOn() const { return rays.densityPerMm2 > 0; }
    bool vesselsOn() const { return vessels.kind != VesselKind::None; }
    bool knotsOn() const { return knots.on(); }
};

/// Whether two configs grow the same log: every key of the schema (config/schema.h) agrees. The
/// species a config was grown from is where its keys came from, not a key: it is not compared.
bool operator==(const LogConfig& a, const LogConfig& b);
inline bool operator!=(const LogConfig& a, const LogConfig& b) { return !(a == b); }

/// The block's placement (block frame → log frame), or nullopt without a block.
std::optional<Placement> blockPlacement(const LogConfig& config);

const char* vesselKindName(VesselKind kind);
const char* knotPlacementName(KnotPlacement placement);

}  // namespace xylo
