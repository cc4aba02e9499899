// OpenVDB grids to a NanoVDB file, by NanoVDB's own converter and writer.
#include "xylo/vdb/nanovdb_io.h"

#include <chrono>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <type_traits>

#include <sys/mman.h>

#include <nanovdb/util/IO.h>
#include <nanovdb/util/OpenToNanoVDB.h>

#include "xylo/core/atomic_file.h"
#include "xylo/core/error.h"

namespace xylo {

namespace {

double secondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

/// Calls `f(grid)` with the grid cast to its OpenVDB type; false for a grid of a type not taken.
template <typename F>
bool withType(const openvdb::GridBase::Ptr& g, F&& f) {
    if (auto x = openvdb::GridBase::grid<openvdb::FloatGrid>(g)) return f(*x), true;
    if (auto x = openvdb::GridBase::grid<openvdb::DoubleGrid>(g)) return f(*x), true;
    if (auto x = openvdb::GridBase::grid<openvdb::Int32Grid>(g)) return f(*x), true;
    if (auto x = openvdb::GridBase::grid<openvdb::BoolGrid>(g)) return f(*x), true;
    if (auto x = openvdb::GridBase::grid<openvdb::Vec3SGrid>(g)) return f(*x), true;
    return false;
}

/// The NanoVDB value type NanoVDB's converter gives an OpenVDB grid.
template <typename OpenGridT>
using NanoValueOf = typename nanovdb::OpenToNanoType<typename OpenGridT::BuildType>::Type;

bool takes(const openvdb::GridBase::Ptr& g) {
    return withType(g, [](const auto&) {});
}

/// The bytes NanoVDB's converter asks for a grid: its own layout (grid, tree, root table,
/// nodes level by level; a name too long for the header goes into blind data), plus a page
/// of slack. tests/test_bake.cpp checks it against the handles' sizes.
template <typename OpenGridT>
uint64_t nanoBytes(const OpenGridT& grid) {
    using NanoT = NanoValueOf<OpenGridT>;
    const std::vector<openvdb::Index32> count = grid.tree().nodeCount();  // leaf, lower, upper, root
    uint64_t bytes = nanovdb::NanoGrid<NanoT>::memUsage() + nanovdb::NanoTree<NanoT>::memUsage() +
                     nanovdb::NanoRoot<NanoT>::memUsage(grid.tree().root().getTableSize()) +
                     uint64_t(count[2]) * nanovdb::NanoUpper<NanoT>::memUsage() +
                     uint64_t(count[1]) * nanovdb::NanoLower<NanoT>::memUsage() +
                     uint64_t(count[0]) * sizeof(nanovdb::NanoLeaf<NanoT>);
    if (grid.getName().size() >= nanovdb::GridData::MaxNameSize)
        bytes += 2 * sizeof(nanovdb::GridBlindMetaData) + grid.getName().size() + 1 + NANOVDB_DATA_ALIGNMENT;
    return bytes + 4096;
}

/// Memory for every grid's NanoVDB copy in turn: allocated once, at the size of the largest,
/// and aligned to 2 MiB with transparent huge pages asked for. A fresh allocation per grid
/// paid the kernel's first-touch page faults for every grid (on this kind of machine about
/// three quarters of the conversion's time); here they are paid once, 512 times fewer.
class ReusedMemory {
public:
    explicit ReusedMemory(uint64_t bytes) {
        constexpr uint64_t huge = uint64_t(2) << 20;
        size_ = (bytes + huge - 1) / huge * huge;
        data_ = std::aligned_alloc(huge, size_);
        if (!data_) throw RuntimeError("cannot allocate " + std::to_string(size_ >> 20) + " MiB for the NanoVDB grids");
#ifdef MADV_HUGEPAGE
        madvise(data_, size_, MADV_HUGEPAGE);  // a hint: without huge pages it still works
#endif
        pool = nanovdb::HostBuffer::createPool(size_, data_);
    }
    ~ReusedMemory() {
        pool = nanovdb::HostBuffer();
        std::free(data_);
    }
    ReusedMemory(const ReusedMemory&) = delete;
    ReusedMemory& operator=(const ReusedMemory&) = delete;
    nanovdb::HostBuffer pool;

private:
    void* data_ = nullptr;
    uint64_t size_ = 0;
};

}  // namespace

NanoVdbFile writeNanoVdb(const std::string& path, const openvdb::GridPtrVec& grids, const Reporter* reporter,
                         bool allStatistics) {
    const nanovdb::StatsMode stats = allStatistics ? nanovdb::StatsMode::All : nanovdb::StatsMode::MinMax;
    NanoVdbFile result;
    for (const openvdb::GridBase::Ptr& g : grids)
        if (!takes(g)) result.skipped.push_back(g->getName() + " (" + g->valueType() + ")");
    if (result.skipped.size() == grids.size()) {
        std::string list;
        for (const std::string& s : result.skipped) list += (list.empty() ? "" : ", ") + s;
        throw InputError(path + ": no grid NanoVDB takes (float, double, int32, bool, vec3s); the grids are " +
                         (list.empty() ? std::string("none") : list));
    }
    // A grid at a time, each its own segment of the file (NanoVDB's readers read them all): the
    // memory of one grid's NanoVDB copy at once, not of all.
    uint64_t largest = 0;
    for (const openvdb::GridBase::Ptr& g : grids)
        withType(g, [&](const auto& grid) { largest = std::max(largest, nanoBytes(grid)); });
    ReusedMemory memory(largest);
    AtomicFile file(path);
    {
        std::ofstream os(file.tempPath(), std::ios::binary);
        if (!os) throw RuntimeError(path + ": cannot write");
        for (const openvdb::GridBase::Ptr& g : grids) {
            if (!takes(g)) continue;
            throwIfInterrupted(reporter);
            const auto convertStart = std::chrono::steady_clock::now();
            nanovdb::GridHandle<> handle;
            withType(g, [&](const auto& grid) {
                using GridT = std::decay_t<decltype(grid)>;
                nanovdb::OpenToNanoVDB<typename GridT::BuildType, NanoValueOf<GridT>> converter;
                converter.setStats(stats);
                handle = converter(grid, memory.pool);
            });
            result.convertSeconds += secondsSince(convertStart);
            const auto writeStart = std::chrono::steady_clock::now();
            nanovdb::io::writeGrid(os, handle, nanovdb::io::Codec::NONE);
            handle.reset();
            memory.pool.reset();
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
    file.commit(reporter);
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
