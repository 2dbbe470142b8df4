// Private helper: numbers in messages, printed so a user can read them back exactly.
#pragma once

#include <string>

namespace grainscale {

/// Shortest representation that round-trips (e.g. "0.1", "2.06e+11", "nan", "inf").
std::string format_number(double value);

}  // namespace grainscale
