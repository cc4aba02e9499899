// `xylo info`: what a .vdb holds — grids, types, active voxels, bounds in mm, value ranges,
// and the file's metadata.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace xylo {

struct GridSummary {
    std::string name, type, gridClass, vectorType;
    uint64_t activeVoxels = 0, leaves = 0, memoryBytes = 0;
    bool half = false;
    double voxelSizeMm = 0;
    double bboxMm[6] = {0, 0, 0, 0, 0, 0};  ///< voxel centres: x0, y0, z0, x1, y1, z1
    std::vector<double> minValue, maxValue;  ///< per component
};

struct FileSummary {
    std::string path;
    uint64_t fileBytes = 0;
    std::string units;  ///< "m" or "mm" (xylo:units; "m" when missing)
    std::string integrity;      ///< "verified" or "unverifiable" (vdb_io.h; damaged files throw)
    std::string integrityNote;  ///< the content hash, or why it is unverifiable
    std::vector<std::pair<std::string, std::string>> metadata;
    std::vector<GridSummary> grids;
};

/// Reads a .vdb and summarises it; throws InputError for a bad file.
FileSummary summarizeVdb(const std::string& path);
/// The summary as text. `brief`: a line per grid and the metadata without the config (which it
/// names, with how to see it): what a newcomer's first look needs, ending where it should.
std::string formatSummary(const FileSummary& summary, bool brief = false);
nlohmann::json summaryToJson(const FileSummary& summary);

}  // namespace xylo
