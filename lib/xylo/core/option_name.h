// How a message names an option of the library's API. The library names its own parameters, as
// its API spells them ("MeshIntakeOptions::repair", "FitOptions::model"); a front end that calls
// them something else — the command line's "--repair", a binding's keyword — installs its spelling
// once, before any work, and every message the library makes from then on uses it: errors,
// warnings, notes, and those kept in output files (cutlist.json's warnings). Without one, a
// message names the API's parameter.
#pragma once

#include <string>

namespace xylo {

/// A front end's name for a library parameter; "" where it has none (the API's name is kept).
using OptionSpelling = std::string (*)(const std::string& parameter);

/// Installs the front end's spelling (nullptr: the API's names). Call before any work starts:
/// messages made earlier keep the spelling they were made with.
void setOptionSpelling(OptionSpelling spelling);

/// `parameter` as the front end in use calls it: option("FitOptions::model") is "--model" under
/// the command line and "FitOptions::model" in a program that installed no spelling.
std::string option(const std::string& parameter);

}  // namespace xylo
