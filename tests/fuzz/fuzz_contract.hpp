// The contract every fuzz target checks: a call on arbitrary input either returns a valid result
// or throws grainscale::InputError with a non-empty message. Anything else (another exception
// type, an empty message, an invalid result) aborts, so libFuzzer records the input as a crash.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "grainscale/error.hpp"

namespace grainscale::fuzz {

[[noreturn]] inline void contract_broken(const std::string& what) {
  std::fprintf(stderr, "fuzz contract broken: %s\n", what.c_str());
  std::abort();
}

/// Checks `condition`; aborts naming `what` when it is false.
inline void require(bool condition, const std::string& what) {
  if (!condition) contract_broken(what);
}

/// Runs `call`; an InputError with a message is an accepted outcome, anything else thrown aborts.
/// Returns true when `call` returned normally.
template <class Call>
bool accepts_or_rejects(Call&& call) {
  try {
    call();
    return true;
  } catch (const InputError& e) {
    require(e.what() != nullptr && e.what()[0] != '\0', "InputError with an empty message");
    return false;
  } catch (const std::exception& e) {
    contract_broken(std::string("unexpected exception (not InputError): ") + e.what());
  } catch (...) {
    contract_broken("unexpected non-std exception");
  }
}

}  // namespace grainscale::fuzz
