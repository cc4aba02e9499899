// The typed exceptions of the library; the CLI maps them to exit codes (2 input, 1 runtime, 130 interrupted).
#pragma once

#include <stdexcept>
#include <string>

#include "xylo/core/option_name.h"

namespace xylo {

/// Bad input from the user: a config, an option, a file. The message names the file, key
/// or line and what was expected. Exit code 2.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;

    /// A bad value of a parameter of the library's API: what() is "PARAMETER: PROBLEM", the
    /// parameter named as the API names it ("SliceOptions::spp", "PlaneRequest::widthPx") and
    /// spelled as the front end in use calls it (option(): the command line's --spp).
    static InputError forParameter(const std::string& parameter, const std::string& problem) {
        InputError e(option(parameter) + ": " + problem);
        e.mParameter = parameter;
        e.mProblem = problem;
        return e;
    }
    /// The parameter a forParameter error is about; empty for any other.
    const std::string& parameter() const { return mParameter; }
    /// What is wrong with it (what() without the parameter's name).
    const std::string& problem() const { return mProblem; }

private:
    std::string mParameter, mProblem;
};

/// A failure while doing valid work (I/O, resources). Exit code 1.
class RuntimeError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// The user interrupted the work (Ctrl-C); nothing half-written is left behind. Exit code 130.
class Interrupted : public std::runtime_error {
public:
    Interrupted() : std::runtime_error("interrupted") {}
};

}  // namespace xylo
