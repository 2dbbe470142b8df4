// Private: the uniqueness rule of names and aliases (case-insensitive over ASCII letters, like
// SQLite's NOCASE), shared by the database build step and MaterialDatabase::add_all().
#pragma once

#include <map>
#include <string>

#include "grainscale/error.hpp"
#include "grainscale/material.hpp"
#include "name_key.hpp"

namespace grainscale::detail {

/// Every name and alias already taken, with a description of its owner.
class NameRegistry {
 public:
  /// Registers `m` without checking (rows already in a database).
  void add(const Material& m) {
    const std::string owner = describe(m);
    taken_.emplace(name_key(m.name), owner);
    for (const auto& a : m.aliases) taken_.emplace(name_key(a), owner);
  }

  /// Throws InputError "<label>: name 'X' is already taken by ..." when any name or alias of `m`
  /// is taken; registers `m` otherwise.
  void claim(const Material& m, const std::string& label) {
    check(m.name, "name", label);
    for (const auto& a : m.aliases) check(a, "alias", label);
    add(m);
  }

 private:
  static std::string describe(const Material& m) {
    return "the " + std::string(to_string(m.origin)) + " material '" + m.name + "'";
  }
  void check(const std::string& word, const char* kind, const std::string& label) const {
    const auto it = taken_.find(name_key(word));
    if (it != taken_.end()) {
      throw InputError(label + ": duplicate " + kind + " '" + word + "': already used by " + it->second +
                       " (names and aliases must be unique, ignoring case)");
    }
  }
  std::map<std::string, std::string> taken_;
};

}  // namespace grainscale::detail
