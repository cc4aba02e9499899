// The bake's limit: copy a baked file's grids (same topology and values) and write them with
// the same compression and fsync. Reading the input is not timed. Prints JSON.
//
//   copy_write IN.vdb OUT.vdb|- [THREADS]
//
// THREADS (default: all cores) caps TBB, which OpenVDB's deep copy uses. OUT "-" copies only:
// bench_bake.py times the copy on one thread and on two to see how the first touch of fresh
// leaf memory, which the bake's compute part holds too, scales on this machine.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>

#include <tbb/global_control.h>

#include "xylo/vdb/vdb_io.h"

int main(int argc, char** argv) {
    if (argc != 3 && argc != 4) {
        std::cerr << "usage: copy_write IN.vdb OUT.vdb|- [THREADS]\n";
        return 2;
    }
    std::unique_ptr<tbb::global_control> cap;
    if (argc == 4) {
        const int threads = std::atoi(argv[3]);
        if (threads < 1) {
            std::cerr << "copy_write: THREADS must be a positive integer, not '" << argv[3] << "'\n";
            return 2;
        }
        cap = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
    }
    try {
        const xylo::VdbContents in = xylo::readVdb(argv[1]);
        const auto start = std::chrono::steady_clock::now();
        openvdb::GridPtrVec copies;
        for (const auto& g : in.grids) copies.push_back(g->deepCopyGrid());
        const auto copied = std::chrono::steady_clock::now();
        if (std::string(argv[2]) != "-") xylo::writeVdbAtomic(argv[2], copies, *in.metadata);
        const auto end = std::chrono::steady_clock::now();
        const double copy = std::chrono::duration<double>(copied - start).count();
        const double write = std::chrono::duration<double>(end - copied).count();
        std::printf("{\"copy_seconds\": %.6f, \"write_seconds\": %.6f, \"total_seconds\": %.6f}\n", copy, write,
                    copy + write);
    } catch (const std::exception& e) {
        std::cerr << "copy_write: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
