#include "grainscale/numeric_format.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cfloat>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace grainscale {
namespace {

// Significant digits of the shortest representation that reads back as `value` (std::to_chars
// without a precision gives exactly that).
int shortest_digits(double value) {
  char buf[32];
  const auto end = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::scientific).ptr;
  int digits = 0;
  for (const char* c = buf; c != end && *c != 'e'; ++c) digits += (*c >= '0' && *c <= '9') ? 1 : 0;
  return digits;
}

bool reads_back(const char* begin, const char* end, double value) {
  double parsed = 0.0;
  std::from_chars(begin, end, parsed);
  return parsed == value;
}

}  // namespace

// The same text as printing with "%.*g" at the smallest precision from 6 on that reads back
// (what this function did with snprintf/strtod), without trying precision after precision.
// For a value whose significand is not a power of two the interval that reads back as it is
// symmetric, so the correctly rounded N-digit decimal reads back as soon as any N-digit decimal
// does: the precision is max(6, shortest digits). At powers of two the interval is lopsided and
// the precisions are tried in turn, with to_chars/from_chars.
std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[32];
  int exponent = 0;
  const bool power_of_two = std::frexp(value, &exponent) == 0.5 || std::frexp(value, &exponent) == -0.5;
  int precision = std::max(6, shortest_digits(value));
  for (;; ++precision) {
    const auto end = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, precision).ptr;
    if (!power_of_two || precision >= 17 || reads_back(buf, end, value)) return std::string(buf, end);
  }
}

std::string format_significant(double value, int digits) {
  if (!std::isfinite(value)) return std::isnan(value) ? "nan" : (value > 0 ? "inf" : "-inf");
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", std::clamp(digits, 1, 17), value);
  return buf;
}

namespace {
bool is_digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }
std::size_t digits_at(const char* s) {
  std::size_t n = 0;
  while (is_digit(s[n])) ++n;
  return n;
}
}  // namespace

std::size_t decimal_number_length(const char* text) {
  std::size_t i = (text[0] == '+' || text[0] == '-') ? 1 : 0;
  const std::size_t integer_digits = digits_at(text + i);
  i += integer_digits;
  std::size_t fraction_digits = 0;
  if (text[i] == '.') {
    fraction_digits = digits_at(text + i + 1);
    if (integer_digits == 0 && fraction_digits == 0) return 0;
    i += 1 + fraction_digits;
  }
  if (integer_digits == 0 && fraction_digits == 0) return 0;
  if (text[i] == 'e' || text[i] == 'E') {
    std::size_t j = i + 1;
    if (text[j] == '+' || text[j] == '-') ++j;
    const std::size_t exponent_digits = digits_at(text + j);
    if (exponent_digits > 0) i = j + exponent_digits;
  }
  return i;
}

std::optional<double> parse_decimal(const std::string& text, std::string& problem) {
  if (text.empty()) {
    problem = "is empty: a number is required";
    return std::nullopt;
  }
  if (decimal_number_length(text.c_str()) != text.size()) {
    std::string word;
    for (const char c : text) word += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (!word.empty() && (word[0] == '+' || word[0] == '-')) word.erase(0, 1);
    problem = word == "inf" || word == "infinity" || word == "nan"
                  ? "is not finite: inf and nan are not accepted"
                  : "is not a number in decimal notation (write e.g. 2.06e11 or 0.29; hexadecimal, spaces and "
                    "trailing characters are not accepted)";
    return std::nullopt;
  }
  errno = 0;
  const double v = std::strtod(text.c_str(), nullptr);
  if (std::isinf(v) || (errno == ERANGE && std::fabs(v) > 1.0)) {
    problem = "is out of range: not finite as a double (magnitude above 1.8e308)";
    return std::nullopt;
  }
  if (v != 0.0 && std::fabs(v) < DBL_MIN) {
    problem = "is subnormal (magnitude below 2.2e-308, the smallest normal double): too small to compute with";
    return std::nullopt;
  }
  if (v == 0.0 && errno == ERANGE) {
    problem = "underflows to 0 (magnitude below 2.2e-308, the smallest normal double)";
    return std::nullopt;
  }
  return v;
}

std::optional<long long> parse_decimal_integer(const std::string& text, std::string& problem) {
  const std::size_t sign = (!text.empty() && (text[0] == '+' || text[0] == '-')) ? 1 : 0;
  if (text.empty() || digits_at(text.c_str() + sign) != text.size() - sign || text.size() == sign) {
    problem = text.empty() ? "is empty: an integer is required"
                           : "is not a decimal integer (hexadecimal, spaces and trailing characters are not accepted)";
    return std::nullopt;
  }
  errno = 0;
  const long long v = std::strtoll(text.c_str(), nullptr, 10);
  if (errno == ERANGE) {
    problem = "is out of range for an integer";
    return std::nullopt;
  }
  return v;
}

}  // namespace grainscale
