// What a slice samples: the procedural field of a config (exact at any resolution) or the
// grids of a baked .vdb (trilinear), behind one small interface.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "xylo/config/config.h"
#include "xylo/config/load.h"
#include "xylo/field/wood_field.h"
#include "xylo/image/plane.h"

namespace xylo {

class SliceSource {
public:
    virtual ~SliceSource() = default;
    /// Fills the outputs (FieldOutputs conventions: the attributes asked for, zeros and
    /// inside = 0 at points outside the log) at every point of the lattice; `footprint` is the
    /// sample's extent, for anti-aliased vessel and ray occupancy.
    virtual void sample(const Lattice& lattice, const Footprint& footprint, const FieldOutputs& out) const = 0;
    /// Whether the source can give this attribute (a .vdb has only the grids it was baked with).
    virtual bool has(const Attribute& attribute) const = 0;
    /// "config oak.toml" or "vdb oak.vdb"; the resolved config as TOML.
    virtual std::string description() const = 0;
    virtual std::string configToml() const = 0;
    /// The log's bounding box, mm.
    virtual BoxMm bounds() const = 0;
};

/// A config's field. `domain` bounds the tables (the plane's box); `footprintMm` tunes them.
std::unique_ptr<SliceSource> configSource(const LogConfig& config, const std::string& name, const BoxMm& domain,
                                          double footprintMm);
/// A baked .vdb (any of its grids named as an attribute, of that attribute's type; world units
/// from xylo:units). Throws InputError for a file that is not a readable .vdb or holds none of
/// the dense attributes' grids (which say where the log is).
std::unique_ptr<SliceSource> vdbSource(const std::string& path);

/// A slice's (or a list of points') source and its plane, from what `xylo slice` (`xylo sample`) is given.
struct OpenedSource {
    std::unique_ptr<SliceSource> source;
    SlicePlane plane;
    std::vector<std::string> warnings;  ///< the config's keys that have no effect; an unverifiable .vdb
};
/// `path` ending in .toml: a config (`patches` merged over it and `sets`, "key=value" as --set
/// gives them, applied, as `xylo bake` takes them), its field's tables bounded by the plane's
/// box padded by a pixel; ending in .vdb: a bake (which takes no patch or set). The plane is
/// `request` made in the source's log. Throws InputError for another extension, a patch or set
/// of a .vdb, and whatever loading the config or the file, or making the plane, throws.
OpenedSource openSliceSource(const std::string& path, const std::vector<std::string>& patches,
                             const std::vector<std::string>& sets, const PlaneRequest& request,
                             const std::string& species = "");

/// The same sources for points within `box` (mm, log frame; the caller pads it as its look-ups
/// need): a config's field with its tables bounded by `box` and tuned to `footprintMm`; a .vdb;
/// or a plan's manifest, of which only the shards within two voxels of `box` are read (each
/// complete, or InputError naming it). `plane` is left empty.
OpenedSource openPointSource(const std::string& path, const std::vector<std::string>& patches,
                             const std::vector<std::string>& sets, const std::string& species, const BoxMm& box,
                             double footprintMm);

}  // namespace xylo
