// Developer tool: fits the damping constant A of every shipped material that has fittable
// restitution measurements (materials_db/restitution.csv: impact speed and radius known) with the
// calibration code (fit_material_damping, calibration.hpp) and writes materials_db/damping_fits.csv,
// which the build merges into the shipped rows. tests/test_calibration.cpp checks that the
// committed file equals a fresh fit.
//
//   grainscale_fit_shipped_damping MATERIALS_DB_DIR > materials_db/damping_fits.csv
#include <fstream>
#include <iostream>
#include <sstream>

#include "csv.hpp"
#include "grainscale/calibration.hpp"
#include "grainscale/error.hpp"
#include "grainscale/material_formats.hpp"
#include "grainscale/numeric_format.hpp"

namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw grainscale::Error("cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

int main(int argc, char** argv) {
  using namespace grainscale;
  if (argc != 2) {
    std::cerr << "usage: grainscale_fit_shipped_damping MATERIALS_DB_DIR > damping_fits.csv\n";
    return 2;
  }
  try {
    const std::string dir = argv[1];
    const std::vector<Material> rows = parse_materials_csv(read_file(dir + "/materials.csv"), "materials.csv");
    const std::vector<RestitutionRecord> records =
        parse_restitution_records_csv(read_file(dir + "/restitution.csv"), "restitution.csv");
    auto find = [&](const std::string& name) -> std::optional<Material> {
      for (const Material& m : rows) {
        if (m.name == name) return m;
      }
      return std::nullopt;
    };
    std::cout << "material,damping_s,damping_uncertainty_s,damping_flag,measurements,reduced_chi2,damping_source\n";
    for (const Material& m : rows) {
      std::vector<RestitutionRecord> own;
      for (const RestitutionRecord& r : records) {
        if (r.material == m.name) own.push_back(r);
      }
      if (own.empty() || !m.poisson_ratio) continue;
      const std::optional<MaterialDampingFit> f = fit_material_damping(m, own, find);
      if (!f) continue;
      std::cout << detail::csv_field(m.name) << ',' << format_number(f->fit.damping_s) << ','
                << format_number(f->fit.damping_uncertainty_s) << ',' << f->flag << ',' << f->measurements << ','
                << format_number(f->fit.reduced_chi2) << ',' << detail::csv_field(f->source) << '\n';
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "grainscale_fit_shipped_damping: " << e.what() << '\n';
    return 1;
  }
}
