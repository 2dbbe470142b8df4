// Private: the comparison key of material names and aliases (case-insensitive over ASCII letters,
// like SQLite's NOCASE): used by the record's rules (material.cpp), the uniqueness rule
// (material_names.hpp), the table and the calibration data.
#pragma once

#include <string>

namespace grainscale::detail {

/// ASCII lower case, the comparison key of names and aliases.
inline std::string name_key(const std::string& s) {
  std::string key = s;
  for (char& c : key) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return key;
}

}  // namespace grainscale::detail
