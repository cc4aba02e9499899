// Summaries of .vdb files for `xylo info`, as text and as JSON.
#include <algorithm>
#include "xylo/vdb/info.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>

#include <openvdb/tools/Count.h>

#include "xylo/vdb/vdb_io.h"

namespace xylo {

namespace {

template <typename GridT>
void valueRange(const GridT& grid, GridSummary& g) {
    using V = typename GridT::ValueType;
    constexpr int n = openvdb::VecTraits<V>::Size;
    g.minValue.assign(n, std::numeric_limits<double>::infinity());
    g.maxValue.assign(n, -std::numeric_limits<double>::infinity());
    for (auto it = grid.cbeginValueOn(); it; ++it) {
        const V v = *it;
        for (int c = 0; c < n; ++c) {
            double x;
            if constexpr (n == 1) x = static_cast<double>(v);
            else x = static_cast<double>(v[c]);
            g.minValue[c] = std::min(g.minValue[c], x);
            g.maxValue[c] = std::max(g.maxValue[c], x);
        }
    }
    if (g.activeVoxels == 0) g.minValue.assign(n, 0.0), g.maxValue.assign(n, 0.0);
}

}  // namespace

FileSummary summarizeVdb(const std::string& path) {
    const VdbContents contents = readVdb(path);
    FileSummary f;
    f.path = path;
    std::error_code ec;
    f.fileBytes = std::filesystem::file_size(path, ec);
    f.units = "m";
    f.integrity = contents.trust == VdbCheck::Verified ? "verified" : "unverifiable";
    f.integrityNote = contents.trust == VdbCheck::Verified ? "content hash " + contents.contentHash : contents.note;
    for (auto it = contents.metadata->beginMeta(); it != contents.metadata->endMeta(); ++it) {
        f.metadata.emplace_back(it->first, it->second->str());
        if (it->first == "xylo:units") f.units = it->second->str();
    }
    const double mm = f.units == "mm" ? 1.0 : 1000.0;
    for (const auto& base : contents.grids) {
        GridSummary g;
        g.name = base->getName();
        g.type = base->valueType();
        g.gridClass = openvdb::GridBase::gridClassToString(base->getGridClass());
        g.vectorType = openvdb::GridBase::vecTypeToString(base->getVectorType());
        g.activeVoxels = base->activeVoxelCount();
        g.leaves = base->baseTree().leafCount();
        g.memoryBytes = base->memUsage();
        g.half = base->saveFloatAsHalf();
        g.voxelSizeMm = base->voxelSize()[0] * mm;
        if (g.activeVoxels > 0) {
            const openvdb::CoordBBox bb = base->evalActiveVoxelBoundingBox();
            // The world box of the active voxels' centres: of the box's eight corners (a turned
            // transform, xylo:up z, swaps and flips axes).
            for (int i = 0; i < 3; ++i) g.bboxMm[i] = 1e300, g.bboxMm[3 + i] = -1e300;
            for (int corner = 0; corner < 8; ++corner) {
                const openvdb::Coord ijk(corner & 1 ? bb.max().x() : bb.min().x(), corner & 2 ? bb.max().y() : bb.min().y(),
                                         corner & 4 ? bb.max().z() : bb.min().z());
                const openvdb::Vec3d w = base->indexToWorld(ijk) * mm;
                for (int i = 0; i < 3; ++i)
                    g.bboxMm[i] = std::min(g.bboxMm[i], w[i]), g.bboxMm[3 + i] = std::max(g.bboxMm[3 + i], w[i]);
            }
        }
        if (auto fg = openvdb::GridBase::grid<openvdb::FloatGrid>(base)) valueRange(*fg, g);
        else if (auto vg = openvdb::GridBase::grid<openvdb::Vec3SGrid>(base)) valueRange(*vg, g);
        else if (auto dg = openvdb::GridBase::grid<openvdb::DoubleGrid>(base)) valueRange(*dg, g);
        f.grids.push_back(std::move(g));
    }
    return f;
}

std::string formatSummary(const FileSummary& f, bool brief) {
    std::ostringstream os;
    os.setf(std::ios::fixed);
    os << f.path << ": " << f.grids.size() << " grids, " << f.fileBytes << " bytes, world units " << f.units << "\n";
    os << "  integrity: " << f.integrity << " (" << f.integrityNote << ")\n";
    if (brief) {
        size_t width = 0;
        for (const GridSummary& g : f.grids) width = std::max(width, g.name.size());
        for (const GridSummary& g : f.grids) {
            os.precision(3);
            os << "  " << g.name << std::string(width + 2 - g.name.size(), ' ') << g.type << ", " << g.activeVoxels
               << " voxels of " << g.voxelSizeMm << " mm, range";
            for (size_t c = 0; c < g.minValue.size(); ++c) os << " [" << g.minValue[c] << ", " << g.maxValue[c] << "]";
            os << "\n";
        }
        size_t configLines = 0;
        for (const auto& [k, v] : f.metadata) {
            if (k == "xylo:config") {
                configLines = static_cast<size_t>(std::count(v.begin(), v.end(), '\n')) + 1;
                continue;
            }
            if (k == "xylo:content_hash" || k == "xylo:file_digest") continue;  // the integrity line says it
            os << "  " << k << " = " << v << "\n";
        }
        if (configLines)
            os << "  xylo:config: the resolved config it was baked from (" << configLines << " lines; xylo info "
               << f.path << " prints it)\n";
        return os.str();
    }
    for (const GridSummary& g : f.grids) {
        os.precision(4);
        os << "  " << g.name << "  " << g.type << (g.half ? " (saved as half)" : "") << ", class " << g.gridClass;
        if (g.type.rfind("vec", 0) == 0) os << ", " << g.vectorType;
        os << "\n    active voxels " << g.activeVoxels << " in " << g.leaves << " leaves, voxel " << g.voxelSizeMm
           << " mm, " << g.memoryBytes << " bytes in memory\n";
        os.precision(3);
        os << "    bbox mm [" << g.bboxMm[0] << ", " << g.bboxMm[1] << ", " << g.bboxMm[2] << "] .. [" << g.bboxMm[3]
           << ", " << g.bboxMm[4] << ", " << g.bboxMm[5] << "]\n";
        os.precision(5);
        os << "    range";
        for (size_t c = 0; c < g.minValue.size(); ++c)
            os << (g.minValue.size() > 1 ? std::string(" ") + "xyz"[c] + " " : " ") << "[" << g.minValue[c] << ", "
               << g.maxValue[c] << "]";
        os << "\n";
    }
    std::string config;
    os << "  metadata\n";
    for (const auto& [k, v] : f.metadata) {
        if (k == "xylo:config") { config = v; continue; }
        os << "    " << k << " = " << v << "\n";
    }
    if (!config.empty()) {
        os << "  xylo:config\n";
        std::istringstream in(config);
        for (std::string line; std::getline(in, line);) os << (line.empty() ? "" : "    ") << line << "\n";
    }
    return os.str();
}

nlohmann::json summaryToJson(const FileSummary& f) {
    nlohmann::json j;
    j["path"] = f.path;
    j["file_bytes"] = f.fileBytes;
    j["units"] = f.units;
    j["integrity"] = f.integrity;
    j["integrity_note"] = f.integrityNote;
    j["metadata"] = nlohmann::json::object();
    for (const auto& [k, v] : f.metadata) j["metadata"][k] = v;
    j["grids"] = nlohmann::json::array();
    for (const GridSummary& g : f.grids) {
        nlohmann::json x;
        x["name"] = g.name;
        x["type"] = g.type;
        x["class"] = g.gridClass;
        x["vector_type"] = g.vectorType;
        x["half"] = g.half;
        x["active_voxels"] = g.activeVoxels;
        x["leaves"] = g.leaves;
        x["memory_bytes"] = g.memoryBytes;
        x["voxel_mm"] = g.voxelSizeMm;
        x["bbox_mm"] = std::vector<double>(g.bboxMm, g.bboxMm + 6);
        x["min"] = g.minValue;
        x["max"] = g.maxValue;
        j["grids"].push_back(x);
    }
    return j;
}

}  // namespace xylo
