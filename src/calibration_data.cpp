// Restitution measurements: the CSV format of `grainscale fit-damping --data` and their checks.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "csv.hpp"
#include "grainscale/calibration.hpp"
#include "grainscale/error.hpp"
#include "grainscale/input_file.hpp"
#include "name_key.hpp"
#include "grainscale/numeric_format.hpp"

namespace grainscale {
namespace {

constexpr const char* kSpeedColumn = "impact_speed_m_s";
constexpr const char* kRestitutionColumn = "restitution";
constexpr const char* kUncertaintyColumn = "uncertainty";

std::string trimmed(const std::string& s) {
  const char* blanks = " \t";
  const std::size_t first = s.find_first_not_of(blanks);
  if (first == std::string::npos) return {};
  return s.substr(first, s.find_last_not_of(blanks) - first + 1);
}

// Comment lines become empty lines, so the CSV reader skips them and line numbers stay true.
// A '#' opens a comment only at the start of a line outside a quoted field (an odd number of
// quotes so far means we are inside one; doubled quotes keep the parity).
std::string blank_out_comments(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  bool in_quotes = false;
  std::size_t i = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;  // a UTF-8 byte-order mark
  while (i < text.size()) {
    std::size_t end = text.find('\n', i);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(i, end - i);
    const std::size_t first = line.find_first_not_of(" \t");
    const bool comment = !in_quotes && first != std::string::npos && line[first] == '#';
    if (!comment) {
      out += line;
      for (char c : line) {
        if (c == '"') in_quotes = !in_quotes;
      }
    }
    if (end < text.size()) out += '\n';
    i = end + 1;
  }
  return out;
}

bool is_blank_record(const detail::CsvRecord& r) {
  for (const auto& f : r.fields) {
    if (!trimmed(f).empty()) return false;
  }
  return true;
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

// A finite decimal number filling the whole (trimmed) field.
double number_field(const std::string& raw, const std::string& where, const char* column, const char* rule) {
  const std::string text = trimmed(raw);
  if (text.empty()) throw InputError(where + ": " + column + " is empty: must be " + rule);
  std::string problem;
  const std::optional<double> v = parse_decimal(text, problem);
  if (!v) throw InputError(where + ": " + column + " = " + quoted(text) + " " + problem + ": must be " + rule);
  return *v;
}

}  // namespace

void RestitutionMeasurement::validate() const {
  const std::string where = label.empty() ? std::string() : label + ": ";
  if (!(std::isfinite(impact_speed_m_s) && impact_speed_m_s > 0.0)) {
    throw InputError(where + kSpeedColumn + " = " + format_number(impact_speed_m_s) +
                     " is out of range: must be a finite speed > 0 m/s");
  }
  if (!(std::isfinite(restitution) && restitution > 0.0 && restitution <= 1.0)) {
    throw InputError(where + kRestitutionColumn + " = " + format_number(restitution) +
                     " is out of range: must lie in (0, 1]");
  }
  if (uncertainty && !(std::isfinite(*uncertainty) && *uncertainty > 0.0)) {
    throw InputError(where + kUncertaintyColumn + " = " + format_number(*uncertainty) +
                     " is out of range: must be a finite number > 0 (the one-sigma uncertainty of restitution)");
  }
}

std::vector<RestitutionMeasurement> parse_restitution_csv(const std::string& text, const std::string& file_label) {
  std::vector<detail::CsvRecord> records = detail::parse_csv(blank_out_comments(text), file_label);
  std::size_t first = 0;
  while (first < records.size() && is_blank_record(records[first])) ++first;
  if (first == records.size()) {
    throw InputError(file_label + ": no header: the first line must name the columns " + kSpeedColumn + "," +
                     kRestitutionColumn + " (optionally ," + kUncertaintyColumn + ")");
  }
  const detail::CsvRecord& header = records[first];
  int speed = -1, restitution = -1, uncertainty = -1;
  for (std::size_t c = 0; c < header.fields.size(); ++c) {
    const std::string name = trimmed(header.fields[c]);
    const std::string key = detail::name_key(name);
    int* slot = key == kSpeedColumn         ? &speed
                : key == kRestitutionColumn ? &restitution
                : key == kUncertaintyColumn ? &uncertainty
                                            : nullptr;
    const std::string where = file_label + " line " + std::to_string(header.line) + " (header)";
    if (!slot) {
      // A number here means the header is missing; any other name is a typo we must not ignore.
      char* end = nullptr;
      std::strtod(name.c_str(), &end);
      const bool numeric = !name.empty() && end && *end == '\0';
      throw InputError(where + ": " +
                       (numeric ? "column " + std::to_string(c + 1) + " is " + quoted(name) +
                                      ", a number: the file needs a header line naming the columns"
                                : "unknown column " + quoted(name)) +
                       " (allowed: " + kSpeedColumn + ", " + kRestitutionColumn + ", " + kUncertaintyColumn + ")");
    }
    if (*slot >= 0) throw InputError(where + ": column " + quoted(name) + " appears twice");
    *slot = static_cast<int>(c);
  }
  for (auto [index, name] : {std::pair<int, const char*>{speed, kSpeedColumn}, {restitution, kRestitutionColumn}}) {
    if (index < 0) {
      throw InputError(file_label + " line " + std::to_string(header.line) + " (header): missing column " +
                       quoted(name) + " (required: " + kSpeedColumn + ", " + kRestitutionColumn + ")");
    }
  }

  std::vector<RestitutionMeasurement> out;
  int row = 0;
  for (std::size_t r = first + 1; r < records.size(); ++r) {
    const detail::CsvRecord& rec = records[r];
    if (is_blank_record(rec)) continue;
    ++row;
    if (static_cast<std::size_t>(row) > kMaxRestitutionRows) {
      throw InputError(file_label + ": more than " + std::to_string(kMaxRestitutionRows) + " measurements (row " +
                       std::to_string(row) + ", line " + std::to_string(rec.line) +
                       "): a damping fit needs a few dozen; the limit keeps a fit within seconds "
                       "(docs/ROBUSTNESS.md, Limits)");
    }
    const std::string where = file_label + " row " + std::to_string(row) + " (line " + std::to_string(rec.line) + ")";
    if (rec.fields.size() != header.fields.size()) {
      throw InputError(where + ": " + std::to_string(rec.fields.size()) + " field" +
                       (rec.fields.size() == 1 ? "" : "s") + ", but the header has " +
                       std::to_string(header.fields.size()));
    }
    RestitutionMeasurement m;
    m.label = where;
    m.impact_speed_m_s =
        number_field(rec.fields[static_cast<std::size_t>(speed)], where, kSpeedColumn, "a finite speed > 0 m/s");
    m.restitution =
        number_field(rec.fields[static_cast<std::size_t>(restitution)], where, kRestitutionColumn, "in (0, 1]");
    if (uncertainty >= 0) {
      m.uncertainty = number_field(rec.fields[static_cast<std::size_t>(uncertainty)], where, kUncertaintyColumn,
                                   "a finite number > 0 (give it on every row, or drop the column)");
    }
    m.validate();
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<RestitutionMeasurement> read_restitution_csv(const std::string& path) {
  return parse_restitution_csv(read_input_file(path, "restitution data", kMaxDataFileBytes), path);
}

}  // namespace grainscale
