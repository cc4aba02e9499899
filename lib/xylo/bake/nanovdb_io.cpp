// OpenVDB grids to a NanoVDB file, by NanoVDB's own converter and writer.
#include "xylo/bake/nanovdb_io.h"

#include <chrono>
#include <filesystem>
#include <fstream>

#include <nanovdb/util/IO.h>
#include <nanovdb/util/OpenToNanoVDB.h>

#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"

namespace xylo {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

/// The NanoVDB handle of a grid of one of the types taken; an empty handle for others.
nanovdb::GridHandle<> convert(const openvdb::GridBase::Ptr& g) {
    if (auto f = openvdb::GridBase::grid<openvdb::FloatGrid>(g)) return nanovdb::openToNanoVDB(*f);
    if (auto d = openvdb::GridBase::grid<openvdb::DoubleGrid>(g)) return nanovdb::openToNanoVDB(*d);
    if (auto i = openvdb::GridBase::grid<openvdb::Int32Grid>(g)) return nanovdb::openToNanoVDB(*i);
    if (auto b = openvdb::GridBase::grid<openvdb::BoolGrid>(g)) return nanovdb::openToNanoVDB(*b);
    if (auto v = openvdb::GridBase::grid<openvdb::Vec3SGrid>(g)) return nanovdb::openToNanoVDB(*v);
    if (auto w = openvdb::GridBase::grid<openvdb::Vec3DGrid>(g)) return nanovdb::openToNanoVDB(*w);
    return {};
}

bool takes(const openvdb::GridBase::Ptr& g) {
    return g->isType<openvdb::FloatGrid>() || g->isType<openvdb::DoubleGrid>() || g->isType<openvdb::Int32Grid>() ||
           g->isType<openvdb::BoolGrid>() || g->isType<openvdb::Vec3SGrid>() || g->isType<openvdb::Vec3DGrid>();
}

}  // namespace

NanoVdbFile writeNanoVdb(const std::string& path, const openvdb::GridPtrVec& grids, const std::atomic<bool>* interrupt) {
    NanoVdbFile result;
    for (const openvdb::GridBase::Ptr& g : grids)
        if (!takes(g)) result.skipped.push_back(g->getName() + " (" + g->valueType() + ")");
    if (result.skipped.size() == grids.size()) {
        std::string list;
        for (const std::string& s : result.skipped) list += (list.empty() ? "" : ", ") + s;
        throw InputError(path + ": no grid NanoVDB takes (float, double, int32, bool, vec3s, vec3d); the grids are " +
                         (list.empty() ? std::string("none") : list));
    }
    // A grid at a time, each its own segment of the file (NanoVDB's readers read them all): the
    // memory of one grid's NanoVDB copy at once, not of all.
    AtomicFile file(path);
    {
        std::ofstream os(file.tempPath(), std::ios::binary);
        if (!os) throw RuntimeError(path + ": cannot write");
        for (const openvdb::GridBase::Ptr& g : grids) {
            if (!takes(g)) continue;
            if (interrupt && interrupt->load()) throw Interrupted();
            const auto convertStart = std::chrono::steady_clock::now();
            const nanovdb::GridHandle<> handle = convert(g);
            result.convertSeconds += secondsSince(convertStart);
            const auto writeStart = std::chrono::steady_clock::now();
            nanovdb::io::writeGrid(os, handle, nanovdb::io::Codec::NONE);
            if (!os) throw RuntimeError(path + ": writing the NanoVDB grid " + g->getName() + " failed (disk full?)");
            result.writeSeconds += secondsSince(writeStart);
            result.written.push_back(g->getName());
        }
        const auto flushStart = std::chrono::steady_clock::now();
        os.flush();
        if (!os) throw RuntimeError(path + ": writing the NanoVDB grids failed (disk full?)");
        result.writeSeconds += secondsSince(flushStart);
    }
    const auto commitStart = std::chrono::steady_clock::now();
    file.commit(interrupt);
    result.writeSeconds += secondsSince(commitStart);
    std::error_code ec;
    result.bytes = std::filesystem::file_size(path, ec);
    return result;
}

std::string nanoVdbPathFor(const std::string& vdbPath) {
    std::filesystem::path p(vdbPath);
    if (p.extension() == ".vdb") return p.replace_extension(".nvdb").string();
    return vdbPath + ".nvdb";
}

}  // namespace xylo
