// The subcommands of `xylo`: each registers its options and runs one library call.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace xylo::cli {

/// Registers a subcommand; the returned function runs it after parsing and gives the exit code.
using Runner = std::function<int()>;
Runner addBake(CLI::App& app);
Runner addInfo(CLI::App& app);
Runner addSlice(CLI::App& app);
Runner addFit(CLI::App& app);
Runner addCut(CLI::App& app);
Runner addConvert(CLI::App& app);
Runner addSample(CLI::App& app);
Runner addSpecies(CLI::App& app);
Runner addKnots(CLI::App& app);
Runner addVerify(CLI::App& app);
Runner addPlan(CLI::App& app);
Runner addMerge(CLI::App& app);
Runner addCheckVdb(CLI::App& app);  ///< the hidden child reader of untrusted .vdb files

}  // namespace xylo::cli
