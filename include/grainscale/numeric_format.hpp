// grainscale/numeric_format.hpp — numbers in messages and tables, printed so that a user can
// read them back exactly.
#pragma once

#include <string>

namespace grainscale {

/// Shortest representation that round-trips (e.g. "0.1", "2.06e+11", "nan", "inf").
std::string format_number(double value);

}  // namespace grainscale
