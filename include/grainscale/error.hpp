// grainscale/error.hpp — the one error hierarchy of the library.
//
// Real failures throw one of these; expected outcomes (a collision that does not end within its
// step limit, an optimiser that stops early) are reported in result structs instead.
// The CLI maps each class to an exit code in exactly one place (cli/main.cpp):
//   InputError -> 2, every other Error -> 1.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>

namespace grainscale {

/// Base of every exception grainscale throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad input: a value out of range, a malformed file, an unknown key. The message names the
/// field (flag, JSON pointer, CSV row/column), the value, and what is allowed. field() is that
/// field when the thrower knows it (a JSON pointer such as "/lab/particle_count", an option such
/// as "rel_tol"; grainscale/validation.hpp sets it), else empty: the CLI maps it to its flag.
class InputError : public Error {
 public:
  explicit InputError(const std::string& message, std::string field = "") : Error(message), field_(std::move(field)) {}
  explicit InputError(const char* message) : Error(message) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

/// A database could not be opened, read or written (the message carries SQLite's error text).
class DatabaseError : public Error {
 public:
  using Error::Error;
};

/// The database is locked by another process past the busy timeout: a transient state, not a bad
/// file. A reader must not fall back to other data (that would show zero rows or "unknown
/// material"); every verb fails with exit 1 and this message.
class DatabaseLockedError : public DatabaseError {
 public:
  using DatabaseError::DatabaseError;
};

/// A numerical solver failed in a way that is not a reportable outcome (the message carries the
/// solver's flag name).
class SolverError : public Error {
 public:
  using Error::Error;
};

}  // namespace grainscale
