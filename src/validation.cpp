// The one range check (include/grainscale/validation.hpp).
#include "grainscale/validation.hpp"

#include <cmath>

#include "grainscale/error.hpp"
#include "grainscale/numeric_format.hpp"

namespace grainscale {
namespace {

[[noreturn]] void out_of_range(const std::string& field, const std::string& value, const std::string& rule,
                               const char* unit, const std::string& context) {
  throw InputError(context + field + " = " + value + (*unit ? " " : "") + unit + " is out of range: " + rule, field);
}

}  // namespace

void require(bool ok, const std::string& field, double value, const std::string& rule, const char* unit,
             const std::string& context) {
  if (!ok) out_of_range(field, format_number(value), rule, unit, context);
}

void require_integer(bool ok, const std::string& field, long long value, const std::string& rule, const char* unit,
                     const std::string& context) {
  if (!ok) out_of_range(field, std::to_string(value), rule, unit, context);
}

void require_positive(const std::string& field, double value, const char* unit, const std::string& context) {
  require(std::isfinite(value) && value > 0.0, field, value, "must be a finite number > 0", unit, context);
}

void require_non_negative(const std::string& field, double value, const char* unit, const std::string& context) {
  require(std::isfinite(value) && value >= 0.0, field, value, "must be a finite number >= 0", unit, context);
}

void require_poisson_ratio(const std::string& field, double value, const std::string& context) {
  require(std::isfinite(value) && value > -1.0 && value < 0.5, field, value, "must lie in (-1, 0.5)", "", context);
}

void require_in(const std::string& field, double value, double lo, double hi, const std::string& range,
                const char* unit, const std::string& context) {
  require(std::isfinite(value) && value >= lo && value <= hi, field, value, "must lie in " + range, unit, context);
}

}  // namespace grainscale
