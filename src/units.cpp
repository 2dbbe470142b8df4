#include "grainscale/units.hpp"

#include <array>
#include <iterator>
#include <cerrno>
#include <cctype>
#include <cmath>
#include <optional>
#include <cstdlib>
#include <limits>
#include <mutex>

#include "grainscale/error.hpp"
#include "grainscale/numeric_format.hpp"
#include "udunits_handles.hpp"
#include "units_detail.hpp"

#ifndef GRAINSCALE_UDUNITS2_XML
#define GRAINSCALE_UDUNITS2_XML "/usr/share/xml/udunits/udunits2.xml"
#endif

namespace grainscale {
namespace {

constexpr std::array<Dimension, 10> kDimensions = {
    Dimension::dimensionless,     Dimension::length,     Dimension::time,    Dimension::speed,
    Dimension::acceleration,      Dimension::pressure,   Dimension::density, Dimension::surface_energy,
    Dimension::dynamic_viscosity, Dimension::plane_angle};

const char* example_of(Dimension d) {
  switch (d) {
    case Dimension::dimensionless: return "0.3";
    case Dimension::length: return "5 cm";
    case Dimension::time: return "100 s";
    case Dimension::speed: return "2 m/s";
    case Dimension::acceleration: return "9.81 m/s^2";
    case Dimension::pressure: return "206 GPa";
    case Dimension::density: return "2 g/cm^3";
    case Dimension::surface_energy: return "0.05 J/m^2";
    case Dimension::dynamic_viscosity: return "1 mPa s";
    case Dimension::plane_angle: return "15 deg";
  }
  return "";
}

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\n\r");
  if (first == std::string::npos) return "";
  const auto last = s.find_last_not_of(" \t\n\r");
  return s.substr(first, last - first + 1);
}

std::string expectation(Dimension d) {
  const std::string what = std::string("expected a ") + to_string(d);
  if (d == Dimension::dimensionless) return what + " number (e.g. \"" + example_of(d) + "\")";
  return what + " (a number and a unit convertible to " + si_unit(d) + ", e.g. \"" + example_of(d) + "\")";
}

// The unit system, read once; UDUNITS-2 is not thread-safe, so every use holds `mutex`.
class UnitSystem {
 public:
  static UnitSystem& instance() {
    static UnitSystem system;
    return system;
  }

  double to_si(const std::string& text, double number, const std::string& unit_text, Dimension d) {
    std::lock_guard<std::mutex> lock(mutex_);
    load();
    detail::UtUnit unit(ut_parse(system_.get(), unit_text.c_str(), UT_UTF8));
    if (!unit) {
      throw InputError("\"" + text + "\": unknown unit \"" + unit_text + "\"; " + expectation(d));
    }
    ut_unit* target = si_[static_cast<std::size_t>(d)].get();
    // UDUNITS-2 also calls reciprocal units convertible (Hz and s, via 1/x): demand that the
    // quotient be dimensionless, so "5 m^-1" is not a length.
    detail::UtUnit quotient(ut_divide(unit.get(), target));
    if (!ut_are_convertible(unit.get(), target) || !quotient || !ut_is_dimensionless(quotient.get())) {
      throw InputError("\"" + text + "\" has the wrong dimension: \"" + unit_text + "\" is not a " + to_string(d) +
                       "; " + expectation(d));
    }
    detail::CvConverter converter(ut_get_converter(unit.get(), target));
    if (!converter) {
      throw InputError("\"" + text + "\": cannot convert \"" + unit_text + "\" to " + si_unit(d));
    }
    // Every scene quantity is on a ratio scale: 0 in the unit is 0 in SI, and twice the number
    // is twice the value. An offset ("cm @ 100", degC) or a logarithmic unit breaks that.
    const double at_zero = cv_convert_double(converter.get(), 0.0);
    const double at_one = cv_convert_double(converter.get(), 1.0);
    const double at_two = cv_convert_double(converter.get(), 2.0);
    if (at_zero != 0.0 || !(std::fabs(at_two - 2.0 * at_one) <= 1e-12 * std::fabs(at_two))) {
      throw InputError("\"" + text + "\": \"" + unit_text + "\" is not a multiplicative unit (it has an " +
                       "offset, like \"@\" or degC, or is logarithmic); a " + to_string(d) +
                       " needs a ratio-scale unit, e.g. \"" + example_of(d) + "\"");
    }
    return cv_convert_double(converter.get(), number);
  }

 private:
  UnitSystem() = default;

  void load() {
    if (system_) return;
    ut_set_error_message_handler(ut_ignore);
    const char* env = std::getenv("UDUNITS2_XML_PATH");
    const std::string path = (env && *env) ? env : GRAINSCALE_UDUNITS2_XML;
    detail::UtSystem system(ut_read_xml(path.c_str()));
    if (!system) {
      throw Error("cannot read the UDUNITS-2 unit database " + path + " (ut_read_xml status " +
                  std::to_string(static_cast<int>(ut_get_status())) +
                  "); install libudunits2-data or set UDUNITS2_XML_PATH");
    }
    for (Dimension d : kDimensions) {
      detail::UtUnit si(d == Dimension::dimensionless ? nullptr : ut_parse(system.get(), si_unit(d), UT_ASCII));
      if (d == Dimension::dimensionless) si.reset(ut_get_dimensionless_unit_one(system.get()));
      if (!si) throw Error(std::string("UDUNITS-2 cannot parse the SI unit ") + si_unit(d));
      si_[static_cast<std::size_t>(d)] = std::move(si);
    }
    // UDUNITS-2 knows "degree", "arcdeg" and the degree sign, but not the common symbol "deg".
    if (detail::UtUnit deg(ut_parse(system.get(), "deg", UT_ASCII)); !deg) {
      detail::UtUnit degree(ut_parse(system.get(), "degree", UT_ASCII));
      if (!degree || ut_map_symbol_to_unit("deg", UT_ASCII, degree.get()) != UT_SUCCESS) {
        throw Error("UDUNITS-2: cannot add the symbol deg for degree");
      }
    }
    system_ = std::move(system);
  }

  std::mutex mutex_;
  detail::UtSystem system_;
  std::array<detail::UtUnit, kDimensions.size()> si_;
};

// Common units, converted without UDUNITS-2 (units_detail.hpp): reading udunits2.xml costs about
// 25 million instructions (4 ms), a quarter of a default `grainscale plan` (docs/PERFORMANCE.md),
// and these spellings are what scenes use. Slopes: UDUNITS-2's converters, printed with %a
// (ut_get_converter to the SI unit; cv_get_expression gave "x" or "<slope>*x" for every entry).
constexpr detail::CommonUnit kCommonUnits[] = {
    {"m", Dimension::length, 0x1p+0},
    {"cm", Dimension::length, 0x1.47ae147ae147bp-7},
    {"mm", Dimension::length, 0x1.0624dd2f1a9fcp-10},
    {"um", Dimension::length, 0x1.0c6f7a0b5ed8dp-20},
    {"km", Dimension::length, 0x1.f4p+9},
    {"s", Dimension::time, 0x1p+0},
    {"ms", Dimension::time, 0x1.0624dd2f1a9fcp-10},
    {"us", Dimension::time, 0x1.0c6f7a0b5ed8dp-20},
    {"min", Dimension::time, 0x1.ep+5},
    {"h", Dimension::time, 0x1.c2p+11},
    {"m/s", Dimension::speed, 0x1p+0},
    {"cm/s", Dimension::speed, 0x1.47ae147ae147bp-7},
    {"mm/s", Dimension::speed, 0x1.0624dd2f1a9fcp-10},
    {"m/s^2", Dimension::acceleration, 0x1p+0},
    {"Pa", Dimension::pressure, 0x1p+0},
    {"kPa", Dimension::pressure, 0x1.f4p+9},
    {"MPa", Dimension::pressure, 0x1.e848p+19},
    {"GPa", Dimension::pressure, 0x1.dcd65p+29},
    {"kg/m^3", Dimension::density, 0x1p+0},
    {"g/cm^3", Dimension::density, 0x1.f3fffffffffffp+9},
    {"J/m^2", Dimension::surface_energy, 0x1p+0},
    {"mJ/m^2", Dimension::surface_energy, 0x1.0624dd2f1a9fcp-10},
    {"N/m", Dimension::surface_energy, 0x1p+0},
    {"Pa s", Dimension::dynamic_viscosity, 0x1p+0},
    {"mPa s", Dimension::dynamic_viscosity, 0x1.0624dd2f1a9fcp-10},
    {"rad", Dimension::plane_angle, 0x1p+0},
    {"deg", Dimension::plane_angle, 0x1.1df46a2529d39p-6},
};

// The slope of a common unit of dimension d; none for any other spelling, another dimension, or
// when UDUNITS2_XML_PATH names another unit database (whose definitions the table does not know).
const detail::CommonUnit* common_unit(const std::string& unit_text, Dimension d) {
  if (const char* env = std::getenv("UDUNITS2_XML_PATH"); env && *env) return nullptr;
  for (const detail::CommonUnit& u : kCommonUnits) {
    if (u.dimension == d && unit_text == u.text) return &u;
  }
  return nullptr;
}

// k when `slope` is 10^k to within 4 ulp, |k| <= 30; none otherwise. UDUNITS-2 forms prefixed
// units by multiplying doubles, so its slope for g/cm^3 is one ulp below 1000 and "2 g/cm^3" would
// become 1999.9999999999998 kg/m^3: a wrong digit in every message and deck that shows it.
std::optional<int> decimal_power(double slope) {
  if (!(slope > 0.0) || !std::isfinite(slope)) return std::nullopt;
  const long k = std::lround(std::log10(slope));
  if (k < -30 || k > 30) return std::nullopt;
  std::string ignored;
  const double power = *parse_decimal("1e" + std::to_string(k), ignored);  // 10^k, correctly rounded
  if (std::fabs(slope - power) > 4.0 * std::numeric_limits<double>::epsilon() * power) return std::nullopt;
  return static_cast<int>(k);
}

// The decimal `number_text` times 10^k, correctly rounded: its exponent shifted by k and the text
// parsed once (so "2.5" g/cm^3 is 2500 and "10" um is the double nearest 1e-5). None when the
// shifted text does not parse (an exponent out of range, a subnormal result).
std::optional<double> shifted_decimal(const std::string& number_text, int k) {
  const std::size_t e = number_text.find_first_of("eE");
  long long exponent = 0;
  std::string problem;
  if (e != std::string::npos) {
    const std::optional<long long> given = parse_decimal_integer(number_text.substr(e + 1), problem);
    if (!given || *given > 100000 || *given < -100000) return std::nullopt;
    exponent = *given;
  }
  return parse_decimal(number_text.substr(0, e) + "e" + std::to_string(exponent + k), problem);
}

// number (written as number_text) times a linear converter's slope: exactly decimal when the slope
// is a power of ten, else the product as UDUNITS-2 forms it.
double scaled(const std::string& number_text, double number, double slope) {
  if (const std::optional<int> k = decimal_power(slope)) {
    if (const std::optional<double> exact = shifted_decimal(number_text, *k)) return *exact;
  }
  return slope * number;
}

}  // namespace

const std::vector<detail::CommonUnit>& detail::common_units() {
  static const std::vector<CommonUnit> all(std::begin(kCommonUnits), std::end(kCommonUnits));
  return all;
}

double detail::udunits_to_si(const std::string& text, double number, const std::string& unit_text, Dimension d) {
  return UnitSystem::instance().to_si(text, number, unit_text, d);
}

const char* to_string(Dimension d) {
  switch (d) {
    case Dimension::dimensionless: return "dimensionless";
    case Dimension::length: return "length";
    case Dimension::time: return "time";
    case Dimension::speed: return "speed";
    case Dimension::acceleration: return "acceleration";
    case Dimension::pressure: return "pressure";
    case Dimension::density: return "density";
    case Dimension::surface_energy: return "surface energy";
    case Dimension::dynamic_viscosity: return "dynamic viscosity";
    case Dimension::plane_angle: return "plane angle";
  }
  return "?";
}

const char* si_unit(Dimension d) {
  switch (d) {
    case Dimension::dimensionless: return "1";
    case Dimension::length: return "m";
    case Dimension::time: return "s";
    case Dimension::speed: return "m/s";
    case Dimension::acceleration: return "m/s^2";
    case Dimension::pressure: return "Pa";
    case Dimension::density: return "kg/m^3";
    case Dimension::surface_energy: return "J/m^2";
    case Dimension::dynamic_viscosity: return "Pa s";
    case Dimension::plane_angle: return "rad";
  }
  return "?";
}

double parse_quantity(const std::string& text, Dimension expected) {
  const std::string trimmed = trim(text);
  // The one number grammar (grainscale/numeric_format.hpp): decimal, no hexadecimal, inf or nan.
  const std::size_t number_length = decimal_number_length(trimmed.c_str());
  if (number_length == 0) {
    throw InputError("\"" + text + "\" does not start with a decimal number; " + expectation(expected));
  }
  std::string problem;
  const std::optional<double> parsed = parse_decimal(trimmed.substr(0, number_length), problem);
  if (!parsed) {
    throw InputError("\"" + text + "\": the number " + problem + "; " + expectation(expected));
  }
  const double number = *parsed;
  const std::string unit_text = trim(trimmed.substr(number_length));
  const bool hexadecimal = (unit_text.size() >= 2 && (unit_text[0] == 'x' || unit_text[0] == 'X') &&
                            std::isxdigit(static_cast<unsigned char>(unit_text[1])) &&
                            trimmed.substr(0, number_length).find_first_not_of("+-0") == std::string::npos) ||
                           unit_text.find("0x") != std::string::npos || unit_text.find("0X") != std::string::npos;
  if (hexadecimal) {
    throw InputError("\"" + text + "\": hexadecimal numbers are not accepted; " + expectation(expected));
  }
  for (const char c : unit_text) {
    // UDUNITS-2's scanner leaks on some control characters, and no unit needs one.
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      throw InputError("\"" + text + "\": the unit contains a control character (code " +
                       std::to_string(static_cast<int>(static_cast<unsigned char>(c))) + "); " + expectation(expected));
    }
  }
  if (unit_text.empty()) {
    if (expected == Dimension::dimensionless) return number;
    throw InputError("\"" + text + "\" has no unit; " + expectation(expected) + ", or a plain JSON number in " +
                     si_unit(expected));
  }
  const std::string number_text = trimmed.substr(0, number_length);
  double value = 0.0;
  if (const detail::CommonUnit* common = common_unit(unit_text, expected)) {
    value = scaled(number_text, number, common->slope);
  } else {
    value = detail::udunits_to_si(text, number, unit_text, expected);
    // A linear converter (0 -> 0) whose slope is a power of ten: the exact decimal, as for the table.
    if (detail::udunits_to_si(text, 0.0, unit_text, expected) == 0.0) {
      const double slope = detail::udunits_to_si(text, 1.0, unit_text, expected);
      if (decimal_power(slope)) value = scaled(number_text, number, slope);
    }
  }
  if (!std::isfinite(value)) {
    throw InputError("\"" + text + "\" is out of range after conversion to " + std::string(si_unit(expected)));
  }
  return value;
}

}  // namespace grainscale
