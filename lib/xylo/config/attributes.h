// The field's attributes: every value a bake, a slice or a cut can ask the wood field for, one
// row of one table each. The grids of a bake (name, type, class, unit, dense or sparse, half),
// the channels of a slice, the names `bake.grids` and `--channels` accept, a .vdb's grids read
// back and the memory estimate all come from the row; a new attribute is a new row in
// attributes.cpp (and, if it is a new quantity, a member of WoodSample that the field fills).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "xylo/config/config.h"
#include "xylo/core/vec.h"

namespace xylo {

/// Everything the field knows at one point, in double precision: the field fills it, the
/// attributes' rows read it.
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
    double knot = 0;            ///< 0 clear wood, 1 a live knot, 2 a dead knot (its bark ring included)
    Vec3d fiber{0, 1, 0};       ///< unit fibre direction, log frame, y component >= 0
    Vec3d gradAge, gradTheta0;  ///< ∇t (years/mm) and ∇θ0 (rad/mm)
};

/// What an attribute's components are, which decides its grid type, how its samples are
/// averaged (a slice's pixel) or interpolated (a .vdb read back) and its EXR channel names.
enum class AttributeKind {
    Scalar,     ///< one float (FloatGrid); channel NAME.V
    Color,      ///< linear RGB (Vec3SGrid, VEC_INVARIANT); channels NAME.R, .G, .B
    Direction,  ///< a unit vector in the world frame (Vec3SGrid, VEC_CONTRAVARIANT_RELATIVE):
                ///< means and interpolations are renormalised; channels NAME.X, .Y, .Z
};

/// One row of the table.
struct Attribute {
    const char* name;     ///< the grid's name, the slice's channel group (EXR layer), the config's name
    AttributeKind kind;
    const char* unit;     ///< the grid's xylo:unit metadata
    bool fogVolume;       ///< OpenVDB's GRID_FOG_VOLUME: what renderers read as a density
    bool sparse;          ///< active only where the value is above zero (occupancies); else every voxel inside
    bool halfAllowed;     ///< `bake.half` may save it as half (growth time may not: its step near t = 40 is 0.03 years)
    bool needsGradients;  ///< its value needs ∇t and ∇θ0 (the fibre direction does)
    /// Whether a config's field has it (null: always); `requirement` says what it needs, for
    /// messages: `grid "vessel" needs vessels (vessels.kind is "none")`.
    bool (*available)(const LogConfig& config);
    const char* requirement;
    /// Its value at a point inside the log (outside, every output holds 0): the components()
    /// doubles of WoodSample at this offset (offsetof: a member, or a Vec3d or Rgb member),
    /// rounded to float, clamped to [0, 1] if `clamp01`. Data, not a function: the field stores
    /// every attribute of every point, and a call per value would cost it 8 %.
    size_t sampleOffset;
    bool clamp01;

    int components() const { return kind == AttributeKind::Scalar ? 1 : 3; }
    /// The value at a point inside the log, as the field stores it.
    void value(const WoodSample& sample, float* out) const;
    /// The EXR channel of a component: "density.V"; "color.R", "color.G", "color.B"; "fiber.X", ….
    std::string channel(int component) const;
    bool availableIn(const LogConfig& config) const { return !available || available(config); }
};

/// Every attribute, in the order a bake writes its grids by default.
const std::vector<Attribute>& attributeTable();
/// The row named `name`, or null.
const Attribute* findAttribute(std::string_view name);
/// The row named `name`, which must be one of the table's (std::logic_error otherwise: a
/// programming error, not an input one).
const Attribute& attribute(std::string_view name);
/// "density, color, …" for messages.
std::string attributeNames();
/// The rows `config` has, in the table's order: the grids a bake writes by default.
std::vector<const Attribute*> defaultAttributes(const LogConfig& config);

}  // namespace xylo
