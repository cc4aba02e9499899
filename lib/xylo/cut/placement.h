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

#include "xylo/core/error.h"
#include "xylo/core/part_placement.h"
#include "xylo/mesh/mesh.h"
#include "xylo/mesh/obb.h"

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
    /// Heights scanned from the log's bottom end up (a cutting list packed into as short a log as
    /// it can be: where a part is put does not depend on the log's length), instead of from
    /// mid-log outward (clear of the ends' checks).
    bool fromBottom = false;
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

/// The 8 corners of a placed part's box, in the log's frame (mm).
std::array<Vec3d, 8> cornersInLog(const PlacedPart& p);

/// A part the log has no room for: what placeParts throws for it, naming it and what it lacks;
/// `part` indexes the parts given. The caller may add which log would fit, or grow the log.
class PartDoesNotFit : public InputError {
public:
    enum class Lack {
        Radius,  ///< too wide for the log's radius anywhere (alone)
        Length,  ///< longer than the log (with the margins at its ends)
        Room,    ///< fits alone, but not beside the parts placed before it
    };
    PartDoesNotFit(const std::string& message, size_t part, Lack lack, double needMm, double heightMm,
                   double halfLengthMm)
        : InputError(message), mPart(part), mLack(lack), mNeedMm(needMm), mHeightMm(heightMm),
          mHalfLengthMm(halfLengthMm) {}
    size_t part() const { return mPart; }
    Lack lack() const { return mLack; }
    /// Radius: the bark radius its end-face box needs (its farthest corner at the least pith
    /// distance, and the margin under the bark), along its length: heightMm ± halfLengthMm up the
    /// log. Length: the least log.length_mm that holds it. Room: a log.length_mm that has room for
    /// it beside the others: packed fromBottom, the least that holds it above them all (the parts
    /// before it are placed as they were); else a suggestion (the log, the part and a kerf long).
    double needMm() const { return mNeedMm; }
    double heightMm() const { return mHeightMm; }
    double halfLengthMm() const { return mHalfLengthMm; }

private:
    size_t mPart;
    Lack mLack;
    double mNeedMm, mHeightMm, mHalfLengthMm;
};

/// Places every part in the log: explicit placements as given (refused, naming the part and the
/// offending distance, where a vertex leaves the log), the others packed around them in a
/// deterministic order (longest parts first): the box's longest axis along the tree axis, the
/// asked sawing pattern, then the first free place scanning heights from mid-log outward,
/// distances from the pith outward (from the least that keeps pithMarginMm clear) and the log's
/// sides around. No two parts' boxes come within kerfMm. A part that fits nowhere is refused by
/// name with what it lacks (PartDoesNotFit). Results are in the order of `parts`.
std::vector<PlacedPart> placeParts(const WoodField& field, const std::vector<MeshPart>& parts,
                                   const std::vector<PlacementRequest>& requests, const PackOptions& options);

/// Whether two placed boxes come within `gapMm` of each other (separating-axis test of the
/// boxes in the log frame, grown by gapMm / 2 each).
bool boxesOverlap(const PlacedPart& a, const PlacedPart& b, double gapMm);

}  // namespace xylo
