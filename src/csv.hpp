// Private: RFC 4180 CSV reading and writing (quoted fields may hold commas, doubled quotes and
// line breaks; CRLF or LF line ends; a UTF-8 byte-order mark is skipped).
#pragma once

#include <string>
#include <vector>

namespace grainscale::detail {

struct CsvRecord {
  std::vector<std::string> fields;
  int line = 0;  ///< 1-based line on which the record starts
};

/// All records, header included. Blank lines are skipped. Throws InputError
/// "<file_label> line N: ..." for an unterminated quote or text after a closing quote.
std::vector<CsvRecord> parse_csv(const std::string& text, const std::string& file_label);

/// The field quoted when it contains a comma, a quote or a line break (quotes doubled).
std::string csv_field(const std::string& value);

}  // namespace grainscale::detail
