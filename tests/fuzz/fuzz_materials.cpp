// Fuzz target: the materials importers (parse_materials_csv / parse_materials_json) on arbitrary
// bytes. The first byte picks the format. Contract (fuzz_contract.hpp): rows that each pass
// Material::validate(), one label per row, and that survive a round trip through both writers
// (materials_to_csv / materials_to_json read back by the parsers, same rows); or an InputError.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "fuzz_contract.hpp"
#include "grainscale/materials.hpp"

namespace {

using grainscale::Material;
using grainscale::fuzz::require;

void require_same_rows(const std::vector<Material>& a, const std::vector<Material>& b, const char* via) {
  require(a.size() == b.size(), std::string("row count changed in the round trip via ") + via);
  for (std::size_t i = 0; i < a.size(); ++i) {
    // The writers print shortest round-trip numbers, so values come back bit-identical.
    const bool same = a[i].name == b[i].name && a[i].aliases == b[i].aliases && a[i].category == b[i].category &&
                      a[i].youngs_modulus_pa == b[i].youngs_modulus_pa && a[i].poisson_ratio == b[i].poisson_ratio &&
                      a[i].density_kg_m3 == b[i].density_kg_m3 && a[i].damping_s == b[i].damping_s &&
                      a[i].friction == b[i].friction && a[i].surface_energy_j_m2 == b[i].surface_energy_j_m2 &&
                      a[i].source == b[i].source && a[i].notes == b[i].notes;
    require(same, std::string("row ") + std::to_string(i + 1) + " changed in the round trip via " + via);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool json = (data[0] & 1) != 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  std::vector<Material> rows;
  std::vector<std::string> labels;
  const bool parsed = grainscale::fuzz::accepts_or_rejects([&] {
    rows = json ? grainscale::parse_materials_json(text, "fuzz.json", &labels)
                : grainscale::parse_materials_csv(text, "fuzz.csv", &labels);
  });
  if (!parsed) return 0;
  require(labels.size() == rows.size(), "one row label per row");
  try {
    for (const Material& m : rows) m.validate();
    require_same_rows(rows, grainscale::parse_materials_csv(grainscale::materials_to_csv(rows), "round trip"), "CSV");
    require_same_rows(rows, grainscale::parse_materials_json(grainscale::materials_to_json(rows), "round trip"),
                      "JSON");
  } catch (const std::exception& e) {
    grainscale::fuzz::contract_broken(std::string("accepted rows fail validation or the round trip: ") + e.what());
  }
  return 0;
}
