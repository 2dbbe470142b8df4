#include "simulate_scene.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <set>

#include "grainscale/error.hpp"

namespace grainscale::cli {
namespace {

constexpr double kPi = 3.14159265358979323846;

using json = nlohmann::json;

struct Reader {
  std::string file;

  [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
    throw InputError(file + ": " + pointer + ": " + what);
  }
  void only_keys(const json& j, const std::string& pointer, const std::set<std::string>& allowed) const {
    if (!j.is_object()) fail(pointer, "must be an object");
    for (const auto& [key, value] : j.items()) {
      (void)value;
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(pointer + "/" + key, "unknown key (allowed: " + list + ")");
      }
    }
  }
  double number(const json& j, const std::string& pointer, const std::string& key, double lo, double hi) const {
    if (!j.contains(key)) fail(pointer + "/" + key, "is required");
    const json& v = j.at(key);
    if (!v.is_number()) fail(pointer + "/" + key, "must be a number in SI units");
    const double x = v.get<double>();
    if (!(std::isfinite(x) && x >= lo && x <= hi)) {
      fail(pointer + "/" + key, "= " + v.dump() + " is out of range: must lie in [" + json(lo).dump() + ", " +
                                    json(hi).dump() + "]");
    }
    return x;
  }
  double number_or(const json& j, const std::string& pointer, const std::string& key, double dflt, double lo,
                   double hi) const {
    return j.contains(key) ? number(j, pointer, key, lo, hi) : dflt;
  }
};

}  // namespace

SimulationScene read_simulation_scene(const std::string& path) {
  Reader r{path};
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the scene file");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    throw InputError(path + ": not valid JSON: " + e.what());
  }
  r.only_keys(doc, "", {"schema_version", "name", "description", "effects", "gravity", "particles", "lengths",
                        "geometry", "lab", "simulation"});
  SimulationScene sc;
  if (doc.contains("schema_version") && doc["schema_version"] != 1) r.fail("/schema_version", "must be 1");
  sc.name = doc.value("name", "scene");
  GranularSystem& s = sc.system;
  s.label = "original";

  if (!doc.contains("effects") || !doc["effects"].is_array()) r.fail("/effects", "must be an array of effect names");
  for (std::size_t i = 0; i < doc["effects"].size(); ++i) {
    const json& e = doc["effects"][i];
    const std::string ptr = "/effects/" + std::to_string(i);
    if (!e.is_string()) r.fail(ptr, "must be a string");
    s.effects.insert(lammps_effect_from_string(e.get<std::string>(), path + ": " + ptr));
  }

  double g = 9.81;
  if (doc.contains("gravity")) {
    r.only_keys(doc["gravity"], "/gravity", {"acceleration"});
    g = r.number(doc["gravity"], "/gravity", "acceleration", 0.0, 1e4);
  }
  double slope_deg = 0.0;
  s.base = BaseKind::rough;
  if (doc.contains("geometry")) {
    const json& geo = doc["geometry"];
    r.only_keys(geo, "/geometry", {"slope_deg", "base", "periodic"});
    slope_deg = r.number_or(geo, "/geometry", "slope_deg", 0.0, 0.0, 90.0);
    if (geo.contains("base")) {
      const std::string b = geo["base"].is_string() ? geo["base"].get<std::string>() : "";
      if (b == "rough") s.base = BaseKind::rough;
      else if (b == "flat") s.base = BaseKind::flat_wall;
      else if (b == "none") s.base = BaseKind::none;
      else r.fail("/geometry/base", "= " + geo["base"].dump() + " must be \"rough\", \"flat\" or \"none\"");
    }
    if (geo.contains("periodic")) {
      if (!geo["periodic"].is_boolean()) r.fail("/geometry/periodic", "must be true or false");
      s.periodic_x = geo["periodic"].get<bool>();
    }
  }
  const double theta = slope_deg * kPi / 180.0;
  // Box frame: x down the slope, y normal to the plane.
  s.gravity_m_s2 = {g * std::sin(theta), -g * std::cos(theta)};

  if (!doc.contains("particles")) r.fail("/particles", "is required");
  const json& p = doc["particles"];
  r.only_keys(p, "/particles", {"material", "count", "radius"});
  if (!p.contains("material")) r.fail("/particles/material", "is required");
  const json& m = p["material"];
  const std::string mp = "/particles/material";
  r.only_keys(m, mp, {"name", "youngs_modulus", "poisson_ratio", "density", "damping", "friction",
                      "rolling_friction", "surface_energy"});
  s.material.youngs_modulus_pa = r.number(m, mp, "youngs_modulus", 1e-300, 1e15);
  s.material.poisson_ratio = r.number(m, mp, "poisson_ratio", -0.999, 0.499);
  s.material.density_kg_m3 = r.number(m, mp, "density", 1e-300, 1e6);
  s.material.damping_s = r.number_or(m, mp, "damping", 0.0, 0.0, 1e3);
  s.material.friction_coefficient = r.number_or(m, mp, "friction", 0.0, 0.0, 1e3);
  s.material.rolling_friction_coefficient = r.number_or(m, mp, "rolling_friction", 0.0, 0.0, 1e3);
  s.material.surface_energy_j_m2 = r.number_or(m, mp, "surface_energy", 0.0, 0.0, 1e6);
  s.fill_count = static_cast<int>(r.number(p, "/particles", "count", 1, 1e7));
  if (!p.contains("radius")) r.fail("/particles/radius", "is required");
  r.only_keys(p["radius"], "/particles/radius", {"mean", "spread"});
  s.mean_radius_m = r.number(p["radius"], "/particles/radius", "mean", 1e-300, 1e6);
  s.radius_spread = r.number_or(p["radius"], "/particles/radius", "spread", 0.0, 0.0, 0.5);

  if (!doc.contains("lengths")) r.fail("/lengths", "is required");
  const json& l = doc["lengths"];
  r.only_keys(l, "/lengths", {"plane_length", "box_height", "base_radius"});
  s.length_m = r.number(l, "/lengths", "plane_length", 1e-300, 1e9);
  s.height_m = r.number(l, "/lengths", "box_height", 1e-300, 1e9);
  s.base_radius_m = r.number_or(l, "/lengths", "base_radius", s.mean_radius_m, 1e-300, 1e6);

  if (doc.contains("lab")) {
    r.only_keys(doc["lab"], "/lab", {"alpha"});
    sc.alpha = r.number_or(doc["lab"], "/lab", "alpha", 16.0, 1e-6, 1e6);
  }

  RunOptions& o = sc.run;
  if (doc.contains("simulation")) {
    const json& j = doc["simulation"];
    const std::string sp = "/simulation";
    r.only_keys(j, sp, {"duration", "steady_from", "block", "sample", "profile_bin", "profile_top", "size_classes",
                        "steps_per_collision", "reference_impact_speed", "end_criterion", "seed"});
    o.duration_s = r.number_or(j, sp, "duration", o.duration_s, 1e-300, 1e9);
    o.steady_from_s = r.number_or(j, sp, "steady_from", 0.5 * o.duration_s, 0.0, 1e9);
    o.block_s = r.number_or(j, sp, "block", o.block_s, 1e-300, 1e9);
    o.sample_s = r.number_or(j, sp, "sample", o.sample_s, 1e-300, 1e9);
    o.profile_bin_m = r.number_or(j, sp, "profile_bin", 2.0 * s.mean_radius_m, 1e-300, 1e9);
    o.profile_top_m = r.number_or(j, sp, "profile_top", s.height_m, 1e-300, 1e9);
    o.size_classes = static_cast<int>(r.number_or(j, sp, "size_classes", o.size_classes, 1, 64));
    o.steps_per_collision = r.number_or(j, sp, "steps_per_collision", o.steps_per_collision, 5, 1e7);
    o.reference_impact_speed_m_s =
        r.number_or(j, sp, "reference_impact_speed", o.reference_impact_speed_m_s, 1e-300, 1e6);
    s.seed = static_cast<unsigned long long>(r.number_or(j, sp, "seed", 1, 0, 1e15));
    if (j.contains("end_criterion")) {
      const std::string c = j["end_criterion"].is_string() ? j["end_criterion"].get<std::string>() : "";
      if (c == "force") o.criterion = EndCriterion::force;
      else if (c == "overlap") o.criterion = EndCriterion::overlap;
      else r.fail(sp + "/end_criterion", "= " + j["end_criterion"].dump() + " must be \"force\" or \"overlap\"");
    }
  }
  try {
    s.validate();
    o.validate();
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
  return sc;
}

}  // namespace grainscale::cli
