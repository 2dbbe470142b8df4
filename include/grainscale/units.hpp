// grainscale/units.hpp — quantities with units ("206 GPa", "2 g/cm^3", "6.25 mm") to SI numbers.
//
// Parsing and conversion go through UDUNITS-2 (its XML database, by default
// /usr/share/xml/udunits/udunits2.xml; the environment variable UDUNITS2_XML_PATH overrides it).
// The database is read only when a unit string is not one of the common spellings ("m", "cm",
// "s", "h", "m/s^2", "GPa", "g/cm^3", "mPa s", "deg", ...), which are converted with UDUNITS-2's
// own factors (src/units.cpp; bit-identical, checked by tests/test_units.cpp) unless
// UDUNITS2_XML_PATH is set.
// The dimension of the unit is checked against what the caller expects: "5 kg" is not a length.
#pragma once

#include <string>

namespace grainscale {

/// The physical dimensions a scene quantity can have, each with its SI unit.
enum class Dimension {
  dimensionless,      ///< 1
  length,             ///< m
  time,               ///< s
  speed,              ///< m/s
  acceleration,       ///< m/s^2
  pressure,           ///< Pa (also Young's modulus)
  density,            ///< kg/m^3
  surface_energy,     ///< J/m^2
  dynamic_viscosity,  ///< Pa s
  plane_angle,        ///< rad ("15 deg", "0.26 rad"; UDUNITS-2 counts the radian as dimensionless)
};

/// "length", "time", ... (for messages).
const char* to_string(Dimension dimension);
/// The SI unit the value is returned in: "m", "s", "m/s", "m/s^2", "Pa", "kg/m^3", "J/m^2", "Pa s",
/// "rad", "1".
const char* si_unit(Dimension dimension);

/// Parses "<number> <unit>" (the unit in UDUNITS-2 syntax, UTF-8, e.g. "6.25 mm", "2 g/cm^3",
/// "9.81 m/s^2", "20 us", "15 deg"; "deg" is added to UDUNITS-2's names of the degree) and returns
/// the value in the SI unit of `expected`. A bare number is accepted only for
/// `Dimension::dimensionless`. Throws InputError naming the text, the expected
/// dimension and its SI unit when the text is malformed, the number is not finite, the unit is
/// unknown or has another dimension. Throws grainscale::Error when the unit database cannot be
/// read. Thread-safe (UDUNITS-2 is not; calls are serialised).
double parse_quantity(const std::string& text, Dimension expected);

}  // namespace grainscale
