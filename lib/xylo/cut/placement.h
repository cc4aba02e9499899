// Where a part sits in the log: the sawyer's decisions (sawing pattern, distance from the pith,
// height, the side of the log) or an explicit placement, and the packing of several parts into
// one log without overlap.
//
// Frames: a part's own frame is its mesh's (mm, as modelled); the log frame is docs/model.md's
// (mm, y the tree axis, the pith at x = z = 0). A placement maps the first to the second:
// pLog = R · pPart + t, R a proper rotation.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "xylo/cut/mesh.h"

namespace xylo {

class WoodField;

/// How a board is sawn from the log, by the angle of the growth rings to the part's widest face
/// (the face spanned by its two longest box axes), seen on the end face:
/// flat (plain-sawn): the rings run about parallel to the widest face (its normal points
/// radially); quarter: about perpendicular (its normal tangential); rift: about 45°.
enum class Sawing { Flat, Quarter, Rift };
const char* sawingName(Sawing sawing);
/// "flat", "quarter" (or "quarter-sawn", ...), "rift"; InputError naming `what` otherwise.
Sawing sawingFromName(const std::string& name, const std::string& what);

/// A part's bounding box in its own frame: centre, unit axes from longest to shortest
/// (right-handed: axis[2] = axis[0] × axis[1]) and half-extents. The mesh's own axes when its
/// axis-aligned box is within 2 % of the volume of the oriented one (a part modelled along its
/// axes, as designers do; the placement's rotation then maps them exactly), else the oriented
/// box (CGAL's optimal bounding box, seeded: the same every run).
struct PartBox {
    Vec3d centre;
    Vec3d axis[3];
    double halfMm[3] = {0, 0, 0};
};
PartBox partBox(const TriangleMesh& mesh);

/// pLog = R · pPart + t.
struct Placement {
    double r[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    Vec3d tMm;

    Vec3d toLog(const Vec3d& pPart) const { return dirToLog(pPart) + tMm; }
    Vec3d dirToLog(const Vec3d& d) const {
        return {r[0][0] * d.x + r[0][1] * d.y + r[0][2] * d.z, r[1][0] * d.x + r[1][1] * d.y + r[1][2] * d.z,
                r[2][0] * d.x + r[2][1] * d.y + r[2][2] * d.z};
    }
    Vec3d dirToPart(const Vec3d& d) const {
        return {r[0][0] * d.x + r[1][0] * d.y + r[2][0] * d.z, r[0][1] * d.x + r[1][1] * d.y + r[2][1] * d.z,
                r[0][2] * d.x + r[1][2] * d.y + r[2][2] * d.z};
    }
    Vec3d toPart(const Vec3d& pLog) const { return dirToPart(pLog - tMm); }
    /// The 4×4 matrix, row-major, of the map from the part's frame to the log's (mm).
    std::array<double, 16> matrix() const;
};

/// What the user asked of one part's placement; unset fields are the packer's to choose.
struct PlacementRequest {
    std::optional<Sawing> sawing;             ///< default flat
    std::optional<double> pithDistanceMm;     ///< of the part's box centre from the pith
    std::optional<double> heightMm;           ///< of its box centre above the log's bottom end
    std::optional<double> azimuthDeg;         ///< the side of the log: θ of the box centre
    /// x, y, z (mm: where the part's box centre goes, log frame), rx, ry, rz (degrees: rotations
    /// of the part as modelled about the log's x, then y, then z axis, R = Rz · Ry · Rx). Excludes
    /// the four above.
    std::optional<std::array<double, 6>> place;
};

struct PackOptions {
    double kerfMm = 3.0;         ///< the saw's cut: the least gap between two parts' boxes
    double pithMarginMm = 10.0;  ///< the least distance from the pith to a part's box (no boxed heart)
    double barkMarginMm = 2.0;   ///< between a part's box and the bark (and the log's ends)
};

struct PlacedPart {
    size_t part = 0;  ///< index into the parts given to placeParts
    PartBox box;
    Placement placement;
    Sawing sawing = Sawing::Flat;
    bool explicitPlace = false;   ///< --place (or place = [...]): sawing is then what the rings make of it
    double pithDistanceMm = 0;    ///< of the box centre
    double heightMm = 0;          ///< of the box centre
    double azimuthDeg = 0;        ///< θ of the box centre
};

/// Places every part in the log: explicit placements as given (refused, naming the part and the
/// offending distance, where a vertex leaves the log), the others packed around them in a
/// deterministic order (longest parts first): the box's longest axis along the tree axis, the
/// asked sawing pattern, then the first free place scanning heights from mid-log outward,
/// distances from the pith outward (from the least that keeps pithMarginMm clear) and the log's
/// sides around. No two parts' boxes come within kerfMm. A part that fits nowhere is refused by
/// name with what it lacks (length, or radius). Results are in the order of `parts`.
std::vector<PlacedPart> placeParts(const WoodField& field, const std::vector<MeshPart>& parts,
                                   const std::vector<PlacementRequest>& requests, const PackOptions& options);

/// Whether two placed boxes come within `gapMm` of each other (separating-axis test of the
/// boxes in the log frame, grown by gapMm / 2 each).
bool boxesOverlap(const PlacedPart& a, const PlacedPart& b, double gapMm);

}  // namespace xylo
