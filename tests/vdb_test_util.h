// OpenVDB made ready once per test program, before its first test: a test file that makes,
// reads or writes grids includes this instead of calling initVdb() itself.
#pragma once

#include "xylo/vdb/vdb_io.h"

namespace xylo::test {

/// Registered when the program starts (an inline variable: one for the whole program).
inline const bool kVdbReady = (initVdb(), true);

}  // namespace xylo::test
