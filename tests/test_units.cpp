#include "grainscale/units.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <string>

#include "grainscale/error.hpp"
#include "units_detail.hpp"

using grainscale::Dimension;
using grainscale::InputError;
using grainscale::parse_quantity;

// Conversion factors are exact SI definitions (1 GPa = 1e9 Pa, 1 g/cm^3 = 1000 kg/m^3, ...);
// 1e-14 relative allows for UDUNITS-2's floating-point scale factors.
TEST_CASE("quantities convert to SI") {
  CHECK(parse_quantity("206 GPa", Dimension::pressure) == Approx(2.06e11).epsilon(1e-14));
  CHECK(parse_quantity("2 g/cm^3", Dimension::density) == Approx(2000.0).epsilon(1e-14));
  CHECK(parse_quantity("6.25 mm", Dimension::length) == Approx(6.25e-3).epsilon(1e-14));
  CHECK(parse_quantity("100 s", Dimension::time) == Approx(100.0).epsilon(1e-14));
  CHECK(parse_quantity("1 h", Dimension::time) == Approx(3600.0).epsilon(1e-14));
  CHECK(parse_quantity("20 us", Dimension::time) == Approx(2e-5).epsilon(1e-14));
  CHECK(parse_quantity("9.81 m/s^2", Dimension::acceleration) == Approx(9.81).epsilon(1e-14));
  CHECK(parse_quantity("5 cm/s", Dimension::speed) == Approx(0.05).epsilon(1e-14));
  CHECK(parse_quantity("1 mPa s", Dimension::dynamic_viscosity) == Approx(1e-3).epsilon(1e-14));
  CHECK(parse_quantity("0.05 N/m", Dimension::surface_energy) == Approx(0.05).epsilon(1e-14));
  CHECK(parse_quantity("  0.3 ", Dimension::dimensionless) == 0.3);
}

TEST_CASE("plane angles: deg (added to UDUNITS-2), degree, rad") {
  const double deg = 3.14159265358979323846 / 180;  // exact definition of the degree
  CHECK(parse_quantity("15 deg", Dimension::plane_angle) == Approx(15 * deg).epsilon(1e-15));
  CHECK(parse_quantity("15 degree", Dimension::plane_angle) == Approx(15 * deg).epsilon(1e-15));
  CHECK(parse_quantity("15 \u00b0", Dimension::plane_angle) == Approx(15 * deg).epsilon(1e-15));
  CHECK(parse_quantity("0.25 rad", Dimension::plane_angle) == 0.25);
  CHECK_THROWS_WITH(parse_quantity("15 m", Dimension::plane_angle), Catch::Contains("wrong dimension"));
  CHECK_THROWS_WITH(parse_quantity("15", Dimension::plane_angle), Catch::Contains("no unit"));
}

TEST_CASE("the dimension is checked and messages say what was expected") {
  try {
    parse_quantity("5 kg", Dimension::length);
    FAIL("no exception");
  } catch (const InputError& e) {
    const std::string what = e.what();
    CHECK(what.find("wrong dimension") != std::string::npos);
    CHECK(what.find("length") != std::string::npos);
    CHECK(what.find("m") != std::string::npos);
  }
  CHECK_THROWS_AS(parse_quantity("5", Dimension::length), InputError);           // unit missing
  CHECK_THROWS_AS(parse_quantity("cm", Dimension::length), InputError);          // number missing
  CHECK_THROWS_AS(parse_quantity("5 furlongz", Dimension::length), InputError);  // unknown unit
  CHECK_THROWS_AS(parse_quantity("inf m", Dimension::length), InputError);
  CHECK_THROWS_AS(parse_quantity("nan s", Dimension::time), InputError);
  CHECK_THROWS_AS(parse_quantity("2 m/s", Dimension::acceleration), InputError);
  CHECK_THROWS_AS(parse_quantity("", Dimension::dimensionless), InputError);
  // UDUNITS-2 converts reciprocal units (1/x); a dimension check must not accept them.
  CHECK_THROWS_AS(parse_quantity("5 m^-1", Dimension::length), InputError);
  CHECK_THROWS_AS(parse_quantity("2 Hz", Dimension::time), InputError);
}

// Found by fuzzing (docs/ROBUSTNESS.md): control characters reached UDUNITS-2's scanner, which
// leaks on some of them; no unit needs one.
TEST_CASE("control characters in a unit are rejected before UDUNITS-2 sees them") {
  CHECK_THROWS_WITH(parse_quantity("1e\f0m", Dimension::length), Catch::Contains("control character (code 12)"));
  CHECK_THROWS_WITH(parse_quantity("5 c\x01m", Dimension::length), Catch::Contains("control character (code 1)"));
  // UDUNITS-2 leaks a few bytes on this one (tests/lsan.supp); what matters is a clear outcome.
  std::string outcome;
  try {
    outcome = std::isfinite(parse_quantity("1 m 0m", Dimension::length)) ? "finite" : "not finite";
  } catch (const InputError& e) {
    outcome = std::string(e.what()).find("\"1 m 0m\"") != std::string::npos ? "named" : e.what();
  }
  CHECK((outcome == "finite" || outcome == "named"));
  CHECK(parse_quantity(" 5 cm\n", Dimension::length) == Approx(0.05).epsilon(1e-14));  // edges are trimmed
}

TEST_CASE("a ratio-scale quantity refuses a unit with an offset or a logarithmic unit") {
  auto message = [](const std::string& text, Dimension d) {
    try {
      parse_quantity(text, d);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  // "10 cm @ 100" was read as 1.1 m, "5 deg @ 10" as 15 degrees.
  CHECK_THAT(message("10 cm @ 100", Dimension::length), Catch::Matchers::Contains("is not a multiplicative unit"));
  CHECK_THAT(message("5 deg @ 10", Dimension::plane_angle), Catch::Matchers::Contains("is not a multiplicative unit"));
  CHECK_THAT(message("2 m/s @ 1", Dimension::speed), Catch::Matchers::Contains("is not a multiplicative unit"));
  CHECK_THAT(message("1 lg(re 1 m)", Dimension::length), !Catch::Matchers::Contains("(accepted)"));
  CHECK(parse_quantity("10 cm", Dimension::length) == Approx(0.1).epsilon(1e-15));
}

TEST_CASE("the number of a quantity is decimal: no hexadecimal, inf, nan or subnormal") {
  for (const char* text : {"0x10 cm", "0X10 cm", "inf m", "nan m", "-inf m", "1e-310 m", "1e999 m", " cm"}) {
    INFO(text);
    CHECK_THROWS_AS(parse_quantity(text, Dimension::length), InputError);
  }
  CHECK_THROWS_WITH(parse_quantity("0x10 cm", Dimension::length), Catch::Matchers::Contains("hexadecimal"));
  CHECK_THROWS_WITH(parse_quantity("1e-310 m", Dimension::length), Catch::Matchers::Contains("subnormal"));
  CHECK_THROWS_WITH(parse_quantity("0x10", Dimension::dimensionless), Catch::Matchers::Contains("hexadecimal"));
  CHECK(parse_quantity("0.5", Dimension::dimensionless) == 0.5);
  CHECK(parse_quantity("2e3 m", Dimension::length) == 2000.0);
}

// The common units are converted without UDUNITS-2 (src/units.cpp). The reference here is the
// installed UDUNITS-2 itself (detail::udunits_to_si reads its XML database): every table slope is
// UDUNITS-2's, bit for bit, and a unit that is not a power of ten of its SI unit (min, h, deg)
// converts exactly as UDUNITS-2 does. A power-of-ten unit gives the correctly rounded decimal
// product instead: the reference is glibc's strtod of the shifted decimal text, with the powers
// from the SI prefixes (written here, not taken from the table), and UDUNITS-2's own product is at
// most 4 ulp away from it.
TEST_CASE("common units: the table slopes are UDUNITS-2 slopes, powers of ten convert as exact decimals") {
  REQUIRE(std::getenv("UDUNITS2_XML_PATH") == nullptr);  // the table is for the default database
  const std::map<std::string, int> si_power = {{"cm", -2}, {"mm", -3},    {"um", -6},     {"km", 3},    {"ms", -3},
                                               {"us", -6}, {"cm/s", -2},  {"mm/s", -3},   {"kPa", 3},   {"MPa", 6},
                                               {"GPa", 9}, {"g/cm^3", 3}, {"mJ/m^2", -3}, {"mPa s", -3}};
  const std::pair<const char*, int> numbers[] = {{"1", 0},    {"0.3", 0},  {"9.81", 0},       {"2.65", 0},
                                                 {"2", -5},   {"0.05", 0}, {"123456.789", 0}, {"7.3", -12},
                                                 {"3.1", 19}, {"-4.5", 0}, {"0", 0}};
  for (const grainscale::detail::CommonUnit& u : grainscale::detail::common_units()) {
    CAPTURE(u.text);
    CHECK(grainscale::detail::udunits_to_si(std::string("1 ") + u.text, 1.0, u.text, u.dimension) == u.slope);
    const auto power = si_power.find(u.text);
    for (const auto& [mantissa, exponent] : numbers) {
      const std::string number = std::string(mantissa) + (exponent ? "e" + std::to_string(exponent) : "");
      CAPTURE(number);
      const std::string text = number + " " + u.text;
      const double udunits =
          grainscale::detail::udunits_to_si(text, std::strtod(number.c_str(), nullptr), u.text, u.dimension);
      const double table = parse_quantity(text, u.dimension);
      if (power == si_power.end()) {
        CHECK(std::memcmp(&udunits, &table, sizeof table) == 0);
      } else {
        const std::string shifted = std::string(mantissa) + "e" + std::to_string(exponent + power->second);
        CHECK(table == std::strtod(shifted.c_str(), nullptr));
        CHECK(std::fabs(table - udunits) <= 4 * std::numeric_limits<double>::epsilon() * std::fabs(table));
      }
    }
    // Another dimension still goes to UDUNITS-2 and is refused there, with its message.
    const Dimension other = u.dimension == Dimension::length ? Dimension::time : Dimension::length;
    CHECK_THROWS_WITH(parse_quantity(std::string("1 ") + u.text, other), Catch::Contains("wrong dimension"));
  }
  // The digits a user wrote: decimal literals are correctly rounded by the compiler.
  CHECK(parse_quantity("2 g/cm^3", Dimension::density) == 2000.0);
  CHECK(parse_quantity("2.5 g/cm^3", Dimension::density) == 2500.0);
  CHECK(parse_quantity("10 um", Dimension::length) == 1e-5);
  CHECK(parse_quantity("0.3 mm", Dimension::length) == 3e-4);
  CHECK(parse_quantity("7.28 GPa", Dimension::pressure) == 7.28e9);
  CHECK(parse_quantity("2.5e-3 cm", Dimension::length) == 2.5e-5);
  CHECK(parse_quantity("1.5 h", Dimension::time) == 5400.0);
  // Spellings UDUNITS-2 parses whose converter is a power of ten get the same exact decimal.
  CHECK(parse_quantity("2 g cm-3", Dimension::density) == 2000.0);
  CHECK(parse_quantity("10 micrometer", Dimension::length) == 1e-5);
  // Spellings outside the table (spaces, exponents without ^, UTF-8) are UDUNITS-2's.
  CHECK(parse_quantity("9.81 m s-2", Dimension::acceleration) == 9.81);
}
