// Private (src/units.cpp, tests/test_units.cpp): the table of common units that parse_quantity
// converts without loading UDUNITS-2's XML database, and the UDUNITS-2 path itself.
#pragma once

#include <vector>
#include <string>

#include "grainscale/units.hpp"

namespace grainscale::detail {

/// A unit string and what UDUNITS-2 2.2.28 (Debian 12, its shipped udunits2.xml) makes of it:
/// the converter to the SI unit of `dimension` is y = slope * x (cv_get_expression: a scale
/// converter or, for slope 1, the trivial one). The slopes are UDUNITS-2's own doubles, not the
/// exact SI factors (g/cm^3 is 0x1.f3fffffffffffp+9, one ulp below 1000); test_units checks each
/// entry against the installed UDUNITS-2, bit for bit. parse_quantity uses a slope that is a power
/// of ten (to 4 ulp) as that exact power: the decimal number's exponent is shifted, so the result
/// is the correctly rounded decimal product (2 g/cm^3 is 2000 kg/m^3, not 1999.9999999999998).
struct CommonUnit {
  const char* text;
  Dimension dimension;
  double slope;
};
const std::vector<CommonUnit>& common_units();

/// number (written as `text`, for messages) in `unit_text`, converted to the SI unit of `d` by
/// UDUNITS-2 (its XML database read on the first call). The path parse_quantity takes for a unit
/// that is not in common_units().
double udunits_to_si(const std::string& text, double number, const std::string& unit_text, Dimension d);

}  // namespace grainscale::detail
