// Fuzz target: parse_quantity on arbitrary text; the first byte picks the expected dimension.
// Contract (fuzz_contract.hpp): a finite number, or an InputError.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_contract.hpp"
#include "grainscale/units.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using grainscale::Dimension;
  static constexpr Dimension kDimensions[] = {
      Dimension::dimensionless, Dimension::length,         Dimension::time,
      Dimension::speed,         Dimension::acceleration,   Dimension::pressure,
      Dimension::density,       Dimension::surface_energy, Dimension::dynamic_viscosity};
  if (size == 0) return 0;
  const Dimension dimension = kDimensions[data[0] % 9];
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  double value = 0.0;
  if (grainscale::fuzz::accepts_or_rejects([&] { value = grainscale::parse_quantity(text, dimension); })) {
    grainscale::fuzz::require(std::isfinite(value), "parse_quantity returned a non-finite value for '" + text + "'");
  }
  return 0;
}
