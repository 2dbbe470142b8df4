// Fuzz target: parse_scene on arbitrary bytes, with the shipped materials as the resolver.
// Contract (fuzz_contract.hpp): a Scene that passes its own validate(), or an InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_contract.hpp"
#include "grainscale/scene.hpp"
#include "grainscale/resolver.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const grainscale::MaterialResolver resolver = grainscale::shipped_material_resolver();
  const std::string text(reinterpret_cast<const char*>(data), size);
  grainscale::Scene scene;
  if (grainscale::fuzz::accepts_or_rejects([&] { scene = grainscale::parse_scene(text, resolver, "fuzz.json"); })) {
    // A parsed scene is already validated: validating it again must not throw.
    try {
      scene.validate();
    } catch (const std::exception& e) {
      grainscale::fuzz::contract_broken(std::string("parsed scene fails validate(): ") + e.what());
    }
  }
  return 0;
}
