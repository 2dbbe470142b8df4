// Test helper: GRAINSCALE_SKIP(reason) ends the current Catch2 test case and has CTest report it
// as skipped, not passed.
//
// Catch2 2.13 (Debian 12's catch2) has no SKIP (Catch2 3.3.0 added it). The macro prints a warning
// that starts with "GRAINSCALE_SKIPPED:" and returns; tests/CMakeLists.txt gives every discovered
// Catch2 test that SKIP_REGULAR_EXPRESSION. CTest's skip expression wins over the exit code, so
// use the macro only before the test case's first assertion (a failure before it would be hidden).
#pragma once

#include <catch2/catch.hpp>

#define GRAINSCALE_SKIP(reason)             \
  do {                                      \
    WARN("GRAINSCALE_SKIPPED: " << reason); \
    return;                                 \
  } while (false)
