// Are two outputs of xylo the same? .vdb files grid by grid (name, type, class, vector type,
// half, transform, metadata) and leaf by leaf (origin, value mask, every buffer value bit for
// bit), with the file metadata; .exr files channel by channel (every value bit for bit) with
// their header attributes. Files of the same kind made by two builds of xylo (the check that
// a change keeps every voxel): OpenVDB writes a random UUID into each file, so the bytes of two
// identical bakes differ and only their contents can be compared.
//
//   same_outputs A B     exit 0: the same; 1: they differ (what differs is printed); 2: bad input
#include <cstdio>
#include <cstring>
#include <map>
#include <string>

#include <openvdb/openvdb.h>

#include "xylo/vdb/vdb_hash.h"
#include "xylo/vdb/vdb_io.h"
#include "xylo/core/error.h"
#include "xylo/image/exr.h"

namespace {

using namespace xylo;

int gDifferences = 0;

void differ(const std::string& what) {
    if (gDifferences++ < 20) std::printf("  %s\n", what.c_str());
}

std::string str(const openvdb::Coord& c) {
    return "(" + std::to_string(c.x()) + ", " + std::to_string(c.y()) + ", " + std::to_string(c.z()) + ")";
}

bool endsWith(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::map<std::string, std::string> metaOf(const openvdb::MetaMap& m) {
    std::map<std::string, std::string> out;
    for (auto it = m.beginMeta(); it != m.endMeta(); ++it) out[it->first] = it->second->str();
    return out;
}

void compareMeta(const std::string& where, const openvdb::MetaMap& a, const openvdb::MetaMap& b) {
    auto ma = metaOf(a), mb = metaOf(b);
    // The file digest is of the file's bytes, OpenVDB's random UUIDs included: two identical
    // bakes' digests differ. The content hash (compared) is what says what a file holds.
    ma.erase(kFileDigestKey);
    mb.erase(kFileDigestKey);
    for (const auto& [k, v] : ma) {
        const auto it = mb.find(k);
        if (it == mb.end()) differ(where + ": metadata " + k + " only in A");
        else if (it->second != v) differ(where + ": metadata " + k + " differs");
    }
    for (const auto& [k, v] : mb)
        if (!ma.count(k)) differ(where + ": metadata " + k + " only in B");
}

template <typename GridT>
void compareTrees(const std::string& name, const GridT& a, const GridT& b) {
    using LeafT = typename GridT::TreeType::LeafNodeType;
    if (a.background() != b.background()) differ(name + ": background differs");
    if (a.tree().leafCount() != b.tree().leafCount())
        differ(name + ": " + std::to_string(a.tree().leafCount()) + " against " + std::to_string(b.tree().leafCount()) +
               " leaves");
    if (a.tree().activeTileCount() != b.tree().activeTileCount()) differ(name + ": active tiles differ");
    size_t leaves = 0, values = 0;
    openvdb::CoordBBox where;  // of the values that differ
    for (auto it = a.tree().cbeginLeaf(); it; ++it) {
        const LeafT* lb = b.tree().probeConstLeaf(it->origin());
        if (!lb) {
            differ(name + ": leaf at " + str(it->origin()) + " only in A");
            continue;
        }
        if (it->getValueMask() != lb->getValueMask()) differ(name + ": value mask of the leaf at " + str(it->origin()));
        const auto* va = it->buffer().data();
        const auto* vb = lb->buffer().data();
        if (std::memcmp(va, vb, sizeof(*va) * LeafT::SIZE) != 0) {
            int n = 0;
            for (openvdb::Index i = 0; i < LeafT::SIZE; ++i)
                if (std::memcmp(&va[i], &vb[i], sizeof(*va)) != 0) {
                    ++n;
                    where.expand(it->offsetToGlobalCoord(i));
                }
            values += n;
            differ(name + ": " + std::to_string(n) + " values of the leaf at " + str(it->origin()));
        }
        ++leaves;
    }
    for (auto it = b.tree().cbeginLeaf(); it; ++it)
        if (!a.tree().probeConstLeaf(it->origin())) differ(name + ": leaf at " + str(it->origin()) + " only in B");
    std::printf("  %s: %zu leaves compared, %zu values differ", name.c_str(), leaves, values);
    if (values) std::printf(", all in the index box %s .. %s", str(where.min()).c_str(), str(where.max()).c_str());
    std::printf("\n");
}

void compareVdb(const std::string& pa, const std::string& pb) {
    const VdbContents a = readVdb(pa), b = readVdb(pb);
    compareMeta("file", *a.metadata, *b.metadata);
    std::map<std::string, openvdb::GridBase::Ptr> gb;
    for (const auto& g : b.grids) gb[g->getName()] = g;
    if (a.grids.size() != b.grids.size())
        differ(std::to_string(a.grids.size()) + " against " + std::to_string(b.grids.size()) + " grids");
    for (size_t i = 0; i < a.grids.size(); ++i) {
        const auto& ga = a.grids[i];
        const std::string name = ga->getName();
        if (i < b.grids.size() && b.grids[i]->getName() != name) differ("grid " + std::to_string(i) + " is " + name +
                                                                         " in A, " + b.grids[i]->getName() + " in B");
        const auto it = gb.find(name);
        if (it == gb.end()) {
            differ(name + ": only in A");
            continue;
        }
        const auto& g2 = it->second;
        if (ga->type() != g2->type()) {
            differ(name + ": type " + ga->type() + " against " + g2->type());
            continue;
        }
        if (ga->getGridClass() != g2->getGridClass()) differ(name + ": grid class differs");
        if (ga->getVectorType() != g2->getVectorType()) differ(name + ": vector type differs");
        if (ga->saveFloatAsHalf() != g2->saveFloatAsHalf()) differ(name + ": half differs");
        if (ga->transform() != g2->transform()) differ(name + ": transform differs");
        compareMeta(name, *ga, *g2);
        if (auto fa = openvdb::GridBase::grid<openvdb::FloatGrid>(ga))
            compareTrees(name, *fa, *openvdb::GridBase::grid<openvdb::FloatGrid>(g2));
        else if (auto va = openvdb::GridBase::grid<openvdb::Vec3SGrid>(ga))
            compareTrees(name, *va, *openvdb::GridBase::grid<openvdb::Vec3SGrid>(g2));
        else
            differ(name + ": a grid type this tool does not compare (" + ga->type() + ")");
    }
    for (const auto& g : b.grids) {
        bool inA = false;
        for (const auto& ga : a.grids) inA = inA || ga->getName() == g->getName();
        if (!inA) differ(g->getName() + ": only in B");
    }
}

void compareExr(const std::string& pa, const std::string& pb) {
    ImageAttributes aa, ab;
    const ImageF a = readExr(pa, &aa), b = readExr(pb, &ab);
    if (a.width() != b.width() || a.height() != b.height()) {
        differ("size differs");
        return;
    }
    if (aa.strings != ab.strings) differ("string attributes differ");
    if (aa.numbers != ab.numbers) differ("number attributes differ");
    if (aa.vectors != ab.vectors) differ("vector attributes differ");
    for (const auto& [name, plane] : a.planes()) {
        const float* other = b.find(name);
        if (!other) {
            differ("channel " + name + " only in A");
            continue;
        }
        size_t n = 0;
        for (size_t i = 0; i < plane.size(); ++i) n += std::memcmp(&plane[i], &other[i], sizeof(float)) != 0;
        if (n) differ("channel " + name + ": " + std::to_string(n) + " values differ");
    }
    for (const auto& [name, plane] : b.planes())
        if (!a.find(name)) differ("channel " + name + " only in B");
    std::printf("  %zu channels of %d x %d compared\n", a.planes().size(), a.width(), a.height());
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: same_outputs A B (two .vdb or two .exr files)\n");
        return 2;
    }
    const std::string a = argv[1], b = argv[2];
    try {
        std::printf("%s against %s\n", a.c_str(), b.c_str());
        if (endsWith(a, ".vdb") && endsWith(b, ".vdb")) compareVdb(a, b);
        else if (endsWith(a, ".exr") && endsWith(b, ".exr")) compareExr(a, b);
        else throw InputError("expected two .vdb or two .exr files");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "same_outputs: %s\n", e.what());
        return 2;
    }
    if (gDifferences) std::printf("DIFFERENT: %d differences\n", gDifferences);
    else std::printf("same\n");
    return gDifferences ? 1 : 0;
}
