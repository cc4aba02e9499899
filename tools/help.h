// The help text's finish: option values named for what they are, and the exit codes.
#pragma once

#include <CLI/CLI.hpp>

namespace xylo::cli {

/// Names every subcommand option's value (MM, N, X,Y,Z, FILE.json, m|mm; CLI11 would print its
/// C++ type, TEXT or INT:INT>=0) and adds the exit codes to the main and each subcommand's help.
/// Call once every subcommand is registered.
void tidyHelp(CLI::App& app);

}  // namespace xylo::cli
