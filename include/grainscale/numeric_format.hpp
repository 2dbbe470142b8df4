// grainscale/numeric_format.hpp — numbers in messages and tables, printed so that a user can
// read them back exactly; and the one grammar in which grainscale reads numbers (flags, unit
// strings, CSV imports and data files).
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace grainscale {

/// Shortest representation that round-trips (e.g. "0.1", "2.06e+11", "nan", "inf").
std::string format_number(double value);

/// `value` to `digits` significant digits (printf's %.*g: "0.294", "6.08", "1.95e-05"; "nan",
/// "inf", "-inf"), for figures in warnings and tables that are not meant to be read back.
std::string format_significant(double value, int digits);

/// Length of the longest prefix of `text` in the decimal number grammar
///   [+-]? (digits [. digits*] | . digits) ([eE] [+-]? digits)?
/// (no hexadecimal, no "inf" or "nan", no leading space); 0 when `text` does not start with one.
std::size_t decimal_number_length(const char* text);

/// `text` read as a whole decimal number (the grammar above, nothing before or after it), a
/// normal or zero double. Returns nothing and sets `problem` (e.g. "is not a decimal number
/// ...", "is out of double range", "is subnormal ...") otherwise.
std::optional<double> parse_decimal(const std::string& text, std::string& problem);

/// The same for an integer: [+-]? digits, within long long.
std::optional<long long> parse_decimal_integer(const std::string& text, std::string& problem);

}  // namespace grainscale
