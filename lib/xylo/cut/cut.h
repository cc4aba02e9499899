// `xylo cut`: part meshes taken in, placed in the log and baked to part grids, with the cutting
// list (cutlist.json) and its picture. The command line parses into CutOptions and calls cutParts.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "xylo/config/config.h"
#include "xylo/fe/fe_mesh.h"
#include "xylo/texture/gltf_out.h"
#include "xylo/mesh/mesh_intake.h"
#include "xylo/texture/obj_out.h"
#include "xylo/cut/part_bake.h"
#include "xylo/cut/placement.h"

namespace xylo {

/// A cutting list file (TOML): the meshes and each part's placement.
///
///     xylo_cutlist = 1
///     meshes = ["seat.obj", "legs.obj"]   # relative to the cutting list's folder
///     mesh_units = "mm"                    # mm, cm, m, in
///     kerf_mm = 3                          # the least gap between two parts
///     [[part]]
///     name = "legs"                        # a part's name: its file's stem, stem-2, ...
///     sawing = "quarter"                   # flat, quarter, rift
///     pith_distance_mm = 60                # of its box centre
///     height_mm = 500                      # of its box centre above the log's bottom end
///     azimuth_deg = 90                     # the side of the log
///     # or place = [x, y, z, rx, ry, rz]   # as --place
struct Cutlist {
    std::string path;
    std::vector<std::string> meshes;  ///< resolved against the list's folder
    std::optional<std::string> meshUnits;
    std::optional<double> kerfMm;
    struct Entry {
        std::string name;
        PlacementRequest request;
        std::string where;  ///< "chair.toml:12", for messages
    };
    std::vector<Entry> entries;
};
/// Reads a cutting list; InputError naming the file, line and key for anything wrong.
Cutlist readCutlist(const std::string& path);

struct CutOptions {
    std::vector<std::string> meshes;  ///< --mesh files, then the cutting list's
    MeshIntakeOptions intake;
    bool unitsGiven = false;          ///< --mesh-units or --scale (else the cutting list's units)
    std::vector<std::string> only;    ///< --part: the parts to cut (empty: all)
    PlacementRequest place;           ///< --sawing, --pith-distance, --height, --azimuth, --place
    std::string cutlist;              ///< --cutlist
    PackOptions pack;
    bool kerfGiven = false;
    /// Grow the log just enough to hold the parts (more rings.years for a part too wide, more
    /// log.length_mm for one too long or crowded out; CutResult::logGrown says how), instead of
    /// refusing them; the parts' files record the grown log.
    bool growLog = false;
    PartBakeOptions bake;
    /// --outputs: PART.vdb (the part grids) and PART.vtu + PART.inp (TetGen's tetrahedra with the
    /// wood's material axes per element, for FE analysis); both by default.
    bool vdb = true, tet = true;
    /// --outputs glb: PART.glb, the part's surface textured from the field (base colour, the fibre
    /// for KHR_materials_anisotropy), `texelsPerMm` on the surface, no side over maxTexturePx.
    /// --outputs obj: PART.obj + .mtl + .png + -roughness.png, the same textured surface;
    /// --outputs exr: PART-maps.exr, the baked maps as data (obj_out.h).
    bool glb = true, obj = true, exr = true;
    /// A part whose texture would be over maxTexturePx at the default texelsPerMm is made at the
    /// finest resolution that fits, with a warning; at one asked for (texelsPerMmGiven), refused.
    double texelsPerMm = 4;
    bool texelsPerMmGiven = false;
    int maxTexturePx = 8192;
    /// The FE meshes' options; fe.tet.tetSizeMm 0: each part's least box extent / 4 (four
    /// quadratic elements across its thinnest side, enough for bending within a few per cent),
    /// coarser where that would make more than maxFeElements (a chair's parts solve on a desktop).
    FeOptions fe;
    size_t maxFeElements = 100000;
    std::string outDir;               ///< -o: one PART.vdb per part and cutlist.json
    std::string layout;               ///< --layout PNG or SVG ("" none)
    std::string report;               ///< --report: where the time went, as JSON ("" none)
};

struct CutPart {
    MeshPart part;
    PlacedPart placed;
    std::string file;  ///< the .vdb, in outDir ("" when not asked for)
    std::string vtu, inp;  ///< the FE mesh's files, in outDir ("" when not asked for)
    std::string feSkipped; ///< why TetGen made no FE mesh of it, beside its other files ("" when it did)
    std::string glbFile;   ///< the textured mesh, in outDir ("" when not asked for)
    GlbFiles glbInfo;
    ObjFiles objInfo;      ///< objInfo.obj "" when not asked for
    std::string mapsFile;  ///< PART-maps.exr ("" when not asked for)
    bool ownUvs = false;   ///< the textures follow the mesh's own UVs
    double textureSeconds = 0;
    FeFiles fe;
    uint64_t activeVoxels = 0;
    double massKg = 0, voxelVolumeMm3 = 0, setupSeconds = 0, maskSeconds = 0, computeSeconds = 0, writeSeconds = 0;
};

struct CutResult {
    std::vector<std::string> cleaning;  ///< "legs.obj: merged 24 duplicate points", ...
    std::vector<std::string> warnings;
    /// The parts left out (MeshIntakeOptions::skipUnrepairable), each with why, as refusals say it.
    struct Skipped {
        std::string name, source;
        std::vector<std::string> reasons;
    };
    std::vector<Skipped> skipped;
    std::vector<CutPart> parts;
    std::vector<std::string> files;     ///< every file written, outDir's cutlist.json last but the layout
    std::string logGrown;               ///< CutOptions::growLog: how the log grew ("" when it did not)
    double intakeSeconds = 0, placeSeconds = 0, totalSeconds = 0;
};

/// The grids of a cut part when the config names none (bake.grids unset): a bake's default set
/// without `age`, `reflectance` and `fiber` — colour, density and the occupancies are what a
/// volume renderer reads; a part's fibre directions are in its FE mesh (each element's L, R, T
/// axes and growth time) and on its surface (the maps and the .glb's anisotropy). A chair's parts
/// at 1 mm then take a third less disk than with the fibre (a half-float vector, 4-6 bytes a
/// voxel in OpenVDB's compression, against about 9 for the rest). Named in bake.grids or --grids,
/// any grid is made.
std::vector<const Attribute*> partDefaultGrids(const LogConfig& config);

/// Everything `xylo cut` does: intake of every mesh, placement (the cutting list's entries over
/// the command line's), the part grids baked and written to outDir with cutlist.json and the
/// layout. The files are made in a folder of their own inside outDir and moved into place only
/// when every one is complete: a failure leaves outDir as it was. `say` hears each step's line
/// (what intake did, each part placed and written). Throws InputError, RuntimeError, Interrupted.
CutResult cutParts(const LogConfig& config, const CutOptions& options,
                   const std::function<void(const std::string&)>& say);

}  // namespace xylo
