// grainscale/validation.hpp — the one range check of the library and the CLI, in the spirit of
// Ceres' option checks: each names the field (a JSON pointer such as "/lab/particle_count", an
// option such as "rel_tol", a CSV column, a CLI flag), the value with its unit and the allowed
// range, and throws an InputError whose field() is that field:
//
//   require_positive("rel_tol", rel_tol);  // "rel_tol = -1 is out of range: must be a finite number > 0"
//
// `context` prefixes the message only ("materials.csv row 3: "); it is not part of the field.
#pragma once

#include <string>

namespace grainscale {

/// Throws InputError("<context><field> = <value>[ <unit>] is out of range: <rule>") with field()
/// `field` unless `ok`. `rule` says what is allowed ("must lie in [1, 64]").
void require(bool ok, const std::string& field, double value, const std::string& rule, const char* unit = "",
             const std::string& context = "");
/// The same for an integer value (printed exactly).
void require_integer(bool ok, const std::string& field, long long value, const std::string& rule, const char* unit = "",
                     const std::string& context = "");

/// value finite and > 0 ("must be a finite number > 0").
void require_positive(const std::string& field, double value, const char* unit = "", const std::string& context = "");
/// value finite and >= 0 ("must be a finite number >= 0").
void require_non_negative(const std::string& field, double value, const char* unit = "",
                          const std::string& context = "");
/// A Poisson ratio: finite, in (-1, 0.5) ("must lie in (-1, 0.5)").
void require_poisson_ratio(const std::string& field, double value, const std::string& context = "");
/// value finite and in [lo, hi]; `range` is how the message writes it ("[1, 1e7]").
void require_in(const std::string& field, double value, double lo, double hi, const std::string& range,
                const char* unit = "", const std::string& context = "");

}  // namespace grainscale
