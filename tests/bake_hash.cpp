// The content hash of a bake, made in this process: `bake_hash CONFIG VOXEL_MM THREADS` prints
// each grid's XXH3-128 content hash (vdb_hash.h) and their combined hash. The same config must
// give the same lines whatever the build (normal, ASan + UBSan, TSan: scripts/sanitize.sh and
// scripts/test.sh compare them) and the thread count: the voxels are the config's, not the
// compiler's or the scheduler's. Exit 2 for bad arguments or a bad config.
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "xylo/bake/bake.h"
#include "xylo/vdb/vdb_hash.h"
#include "xylo/config/load.h"

int main(int argc, char** argv) {
    if (argc != 4) {
        std::fprintf(stderr, "usage: bake_hash CONFIG VOXEL_MM THREADS\n");
        return 2;
    }
    try {
        using namespace xylo;
        ConfigSources sources;
        sources.path = argv[1];
        const LogConfig config = loadConfig(sources).config;
        BakeOptions options = bakeOptionsFrom(config);
        options.voxelMm = std::stod(argv[2]);
        options.threads = std::atoi(argv[3]);
        const BakeResult r = bake(config, options);
        std::vector<Hash128> hashes;
        for (const auto& grid : r.grids) {
            const auto h = gridContentHash(*grid);
            if (!h) throw std::runtime_error("grid " + grid->getName() + " has no content hash");
            hashes.push_back(*h);
            std::printf("%-12s %s\n", grid->getName().c_str(), h->hex().c_str());
        }
        std::printf("%-12s %s\n", "grids", fileContentHash(hashes, openvdb::MetaMap()).hex().c_str());
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bake_hash: %s\n", e.what());
        return 2;
    }
}
