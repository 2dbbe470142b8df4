#include "grainscale/scene.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "grainscale/error.hpp"
#include "grainscale/input_file.hpp"
#include "grainscale/material.hpp"
#include "grainscale/units.hpp"
#include "grainscale/validation.hpp"
#include "grainscale/numeric_format.hpp"
#include "json_checked.hpp"

namespace grainscale {

using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// Materials
// ---------------------------------------------------------------------------------------------

ElasticMaterial SceneMaterial::elastic() const {
  ElasticMaterial m;
  m.youngs_modulus_pa = youngs_modulus_pa;
  m.poisson_ratio = poisson_ratio;
  m.density_kg_m3 = density_kg_m3;
  m.damping_s = damping_s;
  return m;
}

// ---------------------------------------------------------------------------------------------
// Cross-field rules (shared by files and programmatic scenes)
// ---------------------------------------------------------------------------------------------
namespace {

// Where each material-level effect parameter lives in a material object, and its meaning.
struct MaterialParameter {
  Effect effect;
  const char* key;
  const char* what;
  const char* example;
  std::optional<double> SceneMaterial::*field;
};

const std::vector<MaterialParameter>& material_parameters() {
  static const std::vector<MaterialParameter> params = {
      {Effect::viscoelastic, "damping", "the dissipative constant A (in s)", "\"20 us\"", &SceneMaterial::damping_s},
      {Effect::coulomb_friction, "friction", "the Coulomb friction coefficient mu", "0.1", &SceneMaterial::friction},
      {Effect::rolling_friction, "rolling_friction", "the rolling-friction coefficient mu_r", "0.01",
       &SceneMaterial::rolling_friction},
      {Effect::cohesion_jkr, "surface_energy", "the surface energy gamma (in J/m^2)", "\"0.05 J/m^2\"",
       &SceneMaterial::surface_energy_j_m2},
  };
  return params;
}

// "/a/b: message", or "/a/b = value ..." when the message starts with the value.
// field() is the pointer.
[[noreturn]] void fail_at(const std::string& pointer, const std::string& message) {
  throw InputError(pointer + (message.rfind("= ", 0) == 0 ? " " : ": ") + message, pointer);
}

void validate_material(const SceneMaterial& m, const std::string& pointer, const Scene& scene) {
  require_positive(pointer + "/youngs_modulus", m.youngs_modulus_pa, "Pa");
  require_poisson_ratio(pointer + "/poisson_ratio", m.poisson_ratio);
  require_positive(pointer + "/density", m.density_kg_m3, "kg/m^3");
  for (const MaterialParameter& p : material_parameters()) {
    const std::optional<double>& value = m.*(p.field);
    if (scene.has(p.effect)) {
      if (!value) {
        fail_at(pointer, "the effect " + std::string(to_string(p.effect)) + " needs " + p.what + ", which material \"" +
                             m.name + "\" does not have (" + m.source + "); give it inline, e.g. {\"name\": \"" +
                             m.name + "\", \"" + p.key + "\": " + p.example + "}");
      }
      require_positive(pointer + "/" + p.key, *value, "");
    } else if (value) {
      require_non_negative(pointer + "/" + p.key, *value);
    }
  }
}

// Ranges and cross-field rules of the /simulation block (docs/scene.md).
void validate_simulation(const Scene& scene) {
  const SimulationSpec& s = *scene.simulation;
  const std::string p = "/simulation";
  if (s.geometry != "inclined_plane") {
    fail_at(p + "/geometry", "= \"" + s.geometry + "\" is not supported: must be \"inclined_plane\"");
  }
  if (!scene.particle_radius_m) fail_at("/particles/radius", "is required by /simulation");
  constexpr double kPi = 3.14159265358979323846;
  if (!(std::isfinite(s.slope_rad) && s.slope_rad >= 0.0 && s.slope_rad < kPi / 2)) {
    fail_at(p + "/slope", "= " + format_number(s.slope_rad) + " rad is out of range: must lie in [0, 90) deg");
  }
  require_in(p + "/particle_count", s.particle_count, 1, 1e7, "[1, 1e7]");
  require_in(p + "/radius_spread", s.radius_spread, 0.0, 0.5, "[0, 0.5]");
  if (s.base == SimulationBase::rough) require_positive(p + "/base_radius", s.base_radius_m, "m");
  require_positive(p + "/periodic_length", s.periodic_length_m, "m");
  require_positive(p + "/box_height", s.box_height_m, "m");
  require_positive(p + "/duration", s.duration_s, "s");
  if (!(std::isfinite(s.averaging_from_s) && s.averaging_from_s >= 0.0 && s.averaging_from_s < s.duration_s)) {
    fail_at(p + "/averaging/from", "= " + format_number(s.averaging_from_s) +
                                       " s is out of range: must lie in [0, duration = " + format_number(s.duration_s) +
                                       " s)");
  }
  require_positive(p + "/averaging/block", s.block_s, "s");
  if (!(std::isfinite(s.sample_s) && s.sample_s > 0.0 && s.sample_s <= s.block_s)) {
    fail_at(p + "/averaging/sample", "= " + format_number(s.sample_s) + " s is out of range: must lie in (0, block = " +
                                         format_number(s.block_s) + " s]");
  }
  require_positive(p + "/profile/bin", s.profile_bin_m, "m");
  if (!(std::isfinite(s.profile_top_m) && s.profile_top_m > s.profile_bin_m)) {
    fail_at(p + "/profile/top", "= " + format_number(s.profile_top_m) +
                                    " m is out of range: must exceed bin = " + format_number(s.profile_bin_m) + " m");
  }
  require_in(p + "/size_classes", s.size_classes, 1, 64, "[1, 64]");
  require_in(p + "/steps_per_collision", s.steps_per_collision, 5.0, 1e7, "[5, 1e7]");
  require_positive(p + "/reference_impact_speed", s.reference_impact_speed_m_s, "m/s");
}

}  // namespace

const char* to_string(SimulationBase base) { return base == SimulationBase::rough ? "rough" : "flat"; }

const char* to_string(RadiusBinning binning) { return binning == RadiusBinning::snap ? "snap" : "continuous"; }

bool Scene::has(Effect effect) const { return std::find(effects.begin(), effects.end(), effect) != effects.end(); }

void Scene::validate() const {
  if (schema_version != 1) {
    fail_at("/schema_version", "= " + std::to_string(schema_version) + " is not supported: must be 1");
  }
  if (effects.empty()) fail_at("/effects", "is empty: list at least one of " + effect_names());
  for (std::size_t i = 0; i < effects.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (effects[i] == effects[j]) {
        fail_at("/effects/" + std::to_string(i), "\"" + std::string(to_string(effects[i])) + "\" is listed twice");
      }
    }
    const EffectRule& rule = rule_for(effects[i]);
    if (rule.needs && !has(*rule.needs)) {
      fail_at("/effects", "the effect " + std::string(to_string(effects[i])) + " needs " + to_string(*rule.needs) +
                              ": add \"" + to_string(*rule.needs) + "\" to /effects");
    }
  }
  if (has(Effect::gravity)) {
    if (!gravity_m_s2) fail_at("/gravity", "is required by the effect gravity: {\"acceleration\": \"9.81 m/s^2\"}");
    require_positive("/gravity/acceleration", *gravity_m_s2, "m/s^2");
  } else if (gravity_m_s2) {
    fail_at("/gravity", "is given but the effect gravity is not listed in /effects: list it or remove the block");
  }

  validate_material(particles, "/particles/material", *this);
  if (wall) validate_material(*wall, "/wall/material", *this);

  const bool stokes = has(Effect::stokes_drag), buoyancy = has(Effect::buoyancy);
  if (stokes || buoyancy) {
    if (!fluid) {
      fail_at("/fluid", std::string("is required by the effect ") + (stokes ? "stokes_drag" : "buoyancy") +
                            ": {\"viscosity\": \"1 mPa s\", \"density\": \"1 g/cm^3\"}");
    }
  } else if (fluid) {
    fail_at("/fluid", "is given but neither stokes_drag nor buoyancy is listed in /effects");
  }
  if (fluid) {
    if (stokes && !fluid->viscosity_pa_s) fail_at("/fluid/viscosity", "is required by the effect stokes_drag");
    if (!stokes && fluid->viscosity_pa_s) {
      fail_at("/fluid/viscosity", "is given but the effect stokes_drag is not listed in /effects");
    }
    if (buoyancy && !fluid->density_kg_m3) fail_at("/fluid/density", "is required by the effect buoyancy");
    if (!buoyancy && fluid->density_kg_m3) {
      fail_at("/fluid/density", "is given but the effect buoyancy is not listed in /effects");
    }
    if (fluid->viscosity_pa_s) require_positive("/fluid/viscosity", *fluid->viscosity_pa_s, "Pa s");
    if (fluid->density_kg_m3) require_positive("/fluid/density", *fluid->density_kg_m3, "kg/m^3");
  }

  if (particle_radius_m) require_positive("/particles/radius", *particle_radius_m, "m");
  for (const NamedLength& l : lengths) require_positive("/lengths/" + l.name, l.value_m, "m");
  if (impact_speeds) {
    if (!has(Effect::hertz)) {
      fail_at("/impact_speeds", "is given but no contact effect (hertz) is listed in /effects");
    }
    require_positive("/impact_speeds/min", impact_speeds->min_m_s, "m/s");
    require_positive("/impact_speeds/max", impact_speeds->max_m_s, "m/s");
    if (impact_speeds->max_m_s < impact_speeds->min_m_s) {
      fail_at("/impact_speeds/max", "= " + format_number(impact_speeds->max_m_s) +
                                        " m/s is below /impact_speeds/min = " + format_number(impact_speeds->min_m_s) +
                                        " m/s");
    }
  }
  for (std::size_t i = 0; i < observation_times_s.size(); ++i) {
    require_positive("/observation_times/" + std::to_string(i), observation_times_s[i], "s");
  }

  if (lab.alpha) {
    require_positive("/lab/alpha", *lab.alpha, "");
    if (lab.max_length_m || lab.min_particle_radius_m || lab.max_particle_radius_m) {
      fail_at("/lab/alpha",
              "cannot be combined with the bounds max_length, min_particle_radius, "
              "max_particle_radius: give either a fixed alpha or bounds");
    }
  }
  if (lab.max_length_m) require_positive("/lab/max_length", *lab.max_length_m, "m");
  if (lab.min_particle_radius_m) {
    require_positive("/lab/min_particle_radius", *lab.min_particle_radius_m, "m");
  }
  if (lab.max_particle_radius_m) {
    require_positive("/lab/max_particle_radius", *lab.max_particle_radius_m, "m");
  }
  if (lab.min_particle_radius_m && lab.max_particle_radius_m &&
      *lab.max_particle_radius_m < *lab.min_particle_radius_m) {
    fail_at("/lab/max_particle_radius",
            "= " + format_number(*lab.max_particle_radius_m) +
                " m is below /lab/min_particle_radius = " + format_number(*lab.min_particle_radius_m) + " m");
  }
  if (!(std::isfinite(lab.centrifuge_min) && lab.centrifuge_min >= 1.0)) {
    fail_at("/lab/centrifuge_factor",
            "minimum = " + format_number(lab.centrifuge_min) + " is out of range: must be a finite number >= 1");
  }
  if (!(std::isfinite(lab.centrifuge_max) && lab.centrifuge_max >= lab.centrifuge_min)) {
    fail_at("/lab/centrifuge_factor", "maximum = " + format_number(lab.centrifuge_max) +
                                          " is out of range: must be finite and >= the minimum " +
                                          format_number(lab.centrifuge_min));
  }
  if (!has(Effect::gravity) && (lab.centrifuge_min != 1.0 || lab.centrifuge_max != 1.0)) {
    fail_at("/lab/centrifuge_factor", "is given but the effect gravity is not listed in /effects");
  }
  if (lab.centrifuge_radius_m) {
    if (!(std::isfinite(*lab.centrifuge_radius_m) && *lab.centrifuge_radius_m > 0.0)) {
      fail_at("/lab/centrifuge_radius",
              "= " + format_number(*lab.centrifuge_radius_m) + " m is out of range: must be a finite length > 0");
    }
    if (lab.centrifuge_max <= 1.0) {
      fail_at("/lab/centrifuge_radius",
              "is given but /lab/centrifuge_factor allows no centrifuge (n = 1): give a "
              "factor or range above 1, or remove the radius");
    }
  }
  if (simulation) validate_simulation(*this);
  if (lab.time_factor) {
    if (has(Effect::gravity)) {
      fail_at("/lab/time_factor",
              "cannot be given with the effect gravity: gravity fixes it, "
              "lambda = sqrt(alpha / n)");
    }
    require_positive("/lab/time_factor", *lab.time_factor, "");
  }
}

// ---------------------------------------------------------------------------------------------
// The JSON reader
// ---------------------------------------------------------------------------------------------
namespace {

std::string escape_key(const std::string& key) { return detail::json_pointer_escape(key); }

std::string child(const std::string& pointer, const std::string& key) { return pointer + "/" + escape_key(key); }

std::string show(const json& v) { return detail::json_excerpt(v); }

std::string type_of(const json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "a boolean";
  if (v.is_number()) return "a number";
  if (v.is_string()) return "a string";
  if (v.is_array()) return "an array";
  return "an object";
}

class Reader {
 public:
  explicit Reader(const MaterialResolver& resolver) : resolver_(resolver) {}

  Scene read(const json& doc) {
    Scene scene;
    const json& root =
        object(doc, "",
               {"schema_version", "name", "description", "effects", "gravity", "particles", "wall", "fluid", "lengths",
                "impact_speeds", "observation_times", "lab", "candidates", "simulation", "criterion"});
    const json& version = required(root, "", "schema_version", "the scene format version, 1");
    if (!version.is_number_integer() || version.get<long long>() != 1) {
      fail("/schema_version", "= " + show(version) + " is not supported: must be the integer 1");
    }
    if (const json* v = find(root, "name")) scene.name = string(*v, "/name");
    if (const json* v = find(root, "description")) scene.description = string(*v, "/description");
    scene.effects = effects(required(root, "", "effects", "a list of effects (" + effect_names() + ")"));

    if (const json* v = find(root, "gravity")) {
      const json& g = object(*v, "/gravity", {"acceleration"});
      scene.gravity_m_s2 = positive(required(g, "/gravity", "acceleration", "an acceleration, e.g. \"9.81 m/s^2\""),
                                    "/gravity/acceleration", Dimension::acceleration);
    }

    const json& particles = object(required(root, "", "particles", "{\"material\": ..., \"radius\": ...}"),
                                   "/particles", {"material", "radius", "diameter"});
    scene.particles = material(required(particles, "/particles", "material", "a material name or object"),
                               "/particles/material", scene);
    const json* radius = find(particles, "radius");
    const json* diameter = find(particles, "diameter");
    if (radius && diameter) fail("/particles/diameter", "cannot be combined with /particles/radius: give one");
    if (!radius && !diameter) fail("/particles", "missing \"radius\" (or \"diameter\"): a length, e.g. \"5 cm\"");
    if (radius) {
      scene.particle_radius_m = positive(*radius, "/particles/radius", Dimension::length);
    } else {
      scene.particle_radius_m = positive(*diameter, "/particles/diameter", Dimension::length) / 2.0;
      scene.radius_given_as_diameter = true;
    }

    if (const json* v = find(root, "wall")) {
      const json& w = object(*v, "/wall", {"material"});
      scene.wall = material(required(w, "/wall", "material", "a material name or object"), "/wall/material", scene);
    }
    if (const json* v = find(root, "fluid")) {
      const json& f = object(*v, "/fluid", {"viscosity", "density"});
      Fluid fluid;
      if (const json* x = find(f, "viscosity")) {
        fluid.viscosity_pa_s = positive(*x, "/fluid/viscosity", Dimension::dynamic_viscosity);
      }
      if (const json* x = find(f, "density")) {
        fluid.density_kg_m3 = positive(*x, "/fluid/density", Dimension::density);
      }
      scene.fluid = fluid;
    }
    if (const json* v = find(root, "lengths")) {
      if (!v->is_object()) fail("/lengths", "expected an object {\"name\": length, ...}, got " + type_of(*v));
      for (const auto& [key, value] : v->items()) {
        if (key == "particle_radius" || key == "particle_diameter" || key.empty()) {
          fail(child("/lengths", key), "this name is reserved or empty: the particle size comes from /particles");
        }
        scene.lengths.push_back({key, positive(value, child("/lengths", key), Dimension::length)});
      }
    }
    if (const json* v = find(root, "impact_speeds")) {
      const json& s = object(*v, "/impact_speeds", {"min", "max"});
      SpeedRange range;
      range.min_m_s = positive(required(s, "/impact_speeds", "min", "a speed, e.g. \"0.05 m/s\""), "/impact_speeds/min",
                               Dimension::speed);
      range.max_m_s = positive(required(s, "/impact_speeds", "max", "a speed, e.g. \"2 m/s\""), "/impact_speeds/max",
                               Dimension::speed);
      scene.impact_speeds = range;
    } else if (scene.has(Effect::viscoelastic)) {
      fail("/impact_speeds",
           "is required by the effect viscoelastic (the restitution is predicted "
           "at these speeds): {\"min\": \"0.05 m/s\", \"max\": \"2 m/s\"}");
    }
    if (const json* v = find(root, "observation_times")) {
      if (!v->is_array()) fail("/observation_times", "expected an array of times, got " + type_of(*v));
      for (std::size_t i = 0; i < v->size(); ++i) {
        scene.observation_times_s.push_back(
            positive((*v)[i], "/observation_times/" + std::to_string(i), Dimension::time));
      }
    }
    if (const json* v = find(root, "criterion")) {
      scene.criterion =
          choice(*v, "/criterion", {"force", "overlap"}) == 0 ? EndCriterion::force : EndCriterion::overlap;
    }
    if (const json* v = find(root, "lab")) scene.lab = lab(*v);
    if (const json* v = find(root, "candidates")) scene.candidates = candidates(*v);
    if (const json* v = find(root, "simulation")) scene.simulation = simulation(*v, scene);

    scene.validate();
    return scene;
  }

 private:
  [[noreturn]] void fail(const std::string& pointer, const std::string& message) const {
    fail_at(pointer.empty() ? "(document root)" : pointer, message);
  }

  const json& object(const json& v, const std::string& pointer, std::vector<std::string> allowed) const {
    if (!v.is_object()) fail(pointer, "expected an object, got " + type_of(v) + " " + show(v));
    for (const auto& item : v.items()) {
      if (std::find(allowed.begin(), allowed.end(), item.key()) == allowed.end()) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(child(pointer, item.key()), "unknown key; allowed here: " + list);
      }
    }
    return v;
  }

  static const json* find(const json& object, const char* key) {
    auto it = object.find(key);
    return it == object.end() ? nullptr : &*it;
  }

  const json& required(const json& object, const std::string& pointer, const char* key, const std::string& what) const {
    const json* v = find(object, key);
    if (!v) fail(pointer.empty() ? "(document root)" : pointer, "missing \"" + std::string(key) + "\": " + what);
    return *v;
  }

  std::string string(const json& v, const std::string& pointer) const {
    if (!v.is_string()) fail(pointer, "expected a string, got " + type_of(v) + " " + show(v));
    return v.get<std::string>();
  }

  double quantity(const json& v, const std::string& pointer, Dimension d) const {
    if (v.is_number()) return v.get<double>();
    if (v.is_string()) {
      try {
        return parse_quantity(v.get<std::string>(), d);
      } catch (const InputError& e) {
        fail(pointer, e.what());
      }
    }
    fail(pointer,
         "expected a " + std::string(to_string(d)) +
             (d == Dimension::dimensionless ? " number"
                                            : std::string(": a number in ") + si_unit(d) + " or a string with a unit") +
             ", got " + type_of(v) + " " + show(v));
  }

  double positive(const json& v, const std::string& pointer, Dimension d) const {
    const double x = quantity(v, pointer, d);
    if (!(std::isfinite(x) && x > 0.0)) {
      fail(pointer, "= " + show(v) + " is out of range: must be > 0");
    }
    return x;
  }

  double non_negative(const json& v, const std::string& pointer, Dimension d) const {
    const double x = quantity(v, pointer, d);
    if (!(std::isfinite(x) && x >= 0.0)) fail(pointer, "= " + show(v) + " is out of range: must be >= 0");
    return x;
  }

  std::vector<Effect> effects(const json& v) const {
    if (!v.is_array())
      fail("/effects", "expected an array of effect names (" + effect_names() + "), got " + type_of(v));
    std::vector<Effect> out;
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string pointer = "/effects/" + std::to_string(i);
      const std::string name = string(v[i], pointer);
      const std::optional<Effect> e = effect_from_string(name);
      if (!e) fail(pointer, "\"" + name + "\" is not an effect; allowed: " + effect_names());
      out.push_back(*e);
    }
    return out;
  }

  SceneMaterial material(const json& v, const std::string& pointer, const Scene& scene) const {
    if (v.is_string()) {
      const std::string name = v.get<std::string>();
      std::optional<SceneMaterial> m = resolver_.find ? resolver_.find(name) : std::nullopt;
      if (!m) {
        fail(pointer, "\"" + name + "\" is not a known material (searched " + resolver_.description +
                          "); give a known name or an inline object {\"name\", \"youngs_modulus\", "
                          "\"poisson_ratio\", \"density\", ...}");
      }
      return *m;
    }
    const json& o = object(v, pointer,
                           {"name", "youngs_modulus", "poisson_ratio", "density", "damping", "friction",
                            "rolling_friction", "surface_energy", "source"});
    SceneMaterial m;
    bool from_database = false;
    if (const json* name = find(o, "name")) {
      m.name = string(*name, child(pointer, "name"));
      if (std::optional<SceneMaterial> row = resolver_.find ? resolver_.find(m.name) : std::nullopt) {
        m = *row;
        from_database = true;
      }
    } else {
      m.name = "inline material at " + pointer;
    }
    std::vector<std::string> overridden;
    auto read = [&](const char* key, Dimension d, auto&& store) {
      if (const json* x = find(o, key)) {
        store(non_negative(*x, child(pointer, key), d));
        overridden.push_back(key);
        return true;
      }
      return false;
    };
    const bool has_y = read("youngs_modulus", Dimension::pressure, [&](double x) { m.youngs_modulus_pa = x; });
    if (const json* x = find(o, "poisson_ratio")) {
      m.poisson_ratio = quantity(*x, child(pointer, "poisson_ratio"), Dimension::dimensionless);
      overridden.push_back("poisson_ratio");
    }
    const bool has_nu = find(o, "poisson_ratio") != nullptr;
    const bool has_rho = read("density", Dimension::density, [&](double x) { m.density_kg_m3 = x; });
    read("damping", Dimension::time, [&](double x) {
      m.damping_s = x;
      m.damping_uncertainty_s.reset();  // the database's uncertainty and fit flag belong to its value
      m.damping_flag.clear();
    });
    read("friction", Dimension::dimensionless, [&](double x) { m.friction = x; });
    read("rolling_friction", Dimension::dimensionless, [&](double x) { m.rolling_friction = x; });
    read("surface_energy", Dimension::surface_energy, [&](double x) {
      m.surface_energy_j_m2 = x;
      m.surface_energy_uncertainty_j_m2.reset();
    });

    for (const MaterialParameter& p : material_parameters()) {
      if (find(o, p.key) && !scene.has(p.effect)) {
        fail(child(pointer, p.key), "is given but the effect " + std::string(to_string(p.effect)) +
                                        " that uses it is not listed in /effects: list it or remove the key");
      }
    }
    if (!from_database) {
      const std::string why = "required for a material not found in " + resolver_.description;
      if (!has_y) fail(pointer, "missing \"youngs_modulus\" (" + why + ")");
      if (!has_nu) fail(pointer, "missing \"poisson_ratio\" (" + why + ")");
      if (!has_rho) fail(pointer, "missing \"density\" (" + why + ")");
    }
    std::string source;
    if (const json* s = find(o, "source")) source = string(*s, child(pointer, "source"));
    if (from_database) {
      if (!overridden.empty()) {
        std::string list;
        for (const std::string& k : overridden) list += (list.empty() ? "" : ", ") + k;
        m.source += "; overridden in the scene: " + list + (source.empty() ? "" : " (" + source + ")");
      }
    } else {
      m.source = source.empty() ? "given in the scene" : source;
    }
    return m;
  }

  std::vector<std::string> string_list(const json& v, const std::string& pointer) const {
    if (!v.is_array()) fail(pointer, "expected an array of strings, got " + type_of(v) + " " + show(v));
    if (v.empty()) fail(pointer, "is empty: list at least one, or leave the key out");
    std::vector<std::string> out;
    for (std::size_t i = 0; i < v.size(); ++i) out.push_back(string(v[i], pointer + "/" + std::to_string(i)));
    return out;
  }

  CandidateFilter candidates(const json& v) const {
    const json& o = object(v, "/candidates", {"categories", "names"});
    if (o.empty()) fail("/candidates", "is empty: give \"categories\" and/or \"names\", or leave it out");
    CandidateFilter f;
    if (const json* x = find(o, "categories")) {
      f.categories = string_list(*x, "/candidates/categories");
      const std::vector<std::string>& allowed = material_categories();
      for (std::size_t i = 0; i < f.categories.size(); ++i) {
        if (std::find(allowed.begin(), allowed.end(), f.categories[i]) == allowed.end()) {
          std::string list;
          for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
          fail("/candidates/categories/" + std::to_string(i),
               "\"" + f.categories[i] + "\" is not a material category; allowed: " + list);
        }
      }
    }
    if (const json* x = find(o, "names")) {
      f.names = string_list(*x, "/candidates/names");
      for (std::size_t i = 0; i < f.names.size(); ++i) {
        const std::string pointer = "/candidates/names/" + std::to_string(i);
        std::optional<SceneMaterial> m;
        try {
          m = resolver_.find ? resolver_.find(f.names[i]) : std::nullopt;
        } catch (const InputError& e) {
          fail(pointer, e.what());
        }
        if (!m) {
          fail(pointer, "\"" + f.names[i] + "\" is not a known material (searched " + resolver_.description + ")");
        }
        f.names[i] = m->name;  // the canonical database name
      }
    }
    return f;
  }

  // An integer in [lo, hi] (hi >= 0); 1000.0 is not an integer here.
  long long integer(const json& v, const std::string& pointer, long long lo, long long hi) const {
    if (!v.is_number_integer()) fail(pointer, "expected an integer, got " + type_of(v) + " " + show(v));
    // nlohmann stores every non-negative integer as unsigned: both bounds apply to it too.
    const bool in_range = v.is_number_unsigned()
                              ? v.get<unsigned long long>() <= static_cast<unsigned long long>(hi) &&
                                    (lo <= 0 || v.get<unsigned long long>() >= static_cast<unsigned long long>(lo))
                              : v.get<long long>() >= lo && v.get<long long>() <= hi;
    if (!in_range) {
      fail(pointer,
           "= " + show(v) + " is out of range: must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return v.get<long long>();
  }

  // One of `names` (the enum's to_string values); returns the index.
  std::size_t choice(const json& v, const std::string& pointer, const std::vector<std::string>& names) const {
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "\"" : ", \"") + n + "\"";
    if (v.is_string()) {
      for (std::size_t i = 0; i < names.size(); ++i) {
        if (v.get<std::string>() == names[i]) return i;
      }
    }
    fail(pointer, "= " + show(v) + " is not allowed: must be one of " + list);
  }

  // The /simulation block. Defaults come from the rest of the scene, so it is read last.
  SimulationSpec simulation(const json& v, const Scene& scene) const {
    const std::string p = "/simulation";
    const json& o =
        object(v, p,
               {"geometry", "slope", "particle_count", "radius_spread", "base", "base_radius", "periodic_length",
                "box_height", "duration", "averaging", "profile", "size_classes", "radius_binning",
                "steps_per_collision", "reference_impact_speed", "end_criterion", "seed"});
    SimulationSpec sim;
    const json& geometry = required(o, p, "geometry", "the kind of system, \"inclined_plane\"");
    choice(geometry, p + "/geometry", {"inclined_plane"});  // the only kind so far
    sim.geometry = geometry.get<std::string>();
    const json& slope = required(o, p, "slope", "the inclination of the plane, e.g. \"15 deg\"");
    if (!slope.is_string()) {
      fail(p + "/slope", "= " + show(slope) + ": give the angle with its unit, e.g. \"15 deg\" or \"0.26 rad\"");
    }
    sim.slope_rad = non_negative(slope, p + "/slope", Dimension::plane_angle);
    sim.particle_count = static_cast<int>(integer(required(o, p, "particle_count", "the number of flowing particles"),
                                                  p + "/particle_count", 1, 10000000));
    if (const json* x = find(o, "radius_spread")) {
      sim.radius_spread = non_negative(*x, p + "/radius_spread", Dimension::dimensionless);
    }
    if (const json* x = find(o, "base")) {
      sim.base = choice(*x, p + "/base", {"rough", "flat"}) == 0 ? SimulationBase::rough : SimulationBase::flat;
    }
    if (const json* x = find(o, "base_radius")) {
      if (sim.base != SimulationBase::rough) fail(p + "/base_radius", "is given but /simulation/base is not \"rough\"");
      sim.base_radius_m = positive(*x, p + "/base_radius", Dimension::length);
    } else {
      sim.base_radius_m = scene.particle_radius_m.value_or(0.0);
    }
    if (const json* x = find(o, "periodic_length")) {
      sim.periodic_length_m = positive(*x, p + "/periodic_length", Dimension::length);
    } else {
      const auto system = std::find_if(scene.lengths.begin(), scene.lengths.end(),
                                       [](const NamedLength& l) { return l.name == "system"; });
      if (system == scene.lengths.end()) {
        fail(p, "missing \"periodic_length\" (the plane length), and /lengths/system is not given to take it from");
      }
      sim.periodic_length_m = system->value_m;
    }
    sim.box_height_m = positive(required(o, p, "box_height", "the initial box height, e.g. \"4 m\""), p + "/box_height",
                                Dimension::length);
    sim.duration_s =
        positive(required(o, p, "duration", "the simulated time, e.g. \"30 s\""), p + "/duration", Dimension::time);
    const json& averaging = object(required(o, p, "averaging", "{\"from\": \"10 s\"}: when the steady state starts"),
                                   p + "/averaging", {"from", "block", "sample"});
    sim.averaging_from_s = non_negative(required(averaging, p + "/averaging", "from", "a time, e.g. \"10 s\""),
                                        p + "/averaging/from", Dimension::time);
    const json* block = find(averaging, "block");
    sim.block_s = block ? positive(*block, p + "/averaging/block", Dimension::time)
                        : (sim.duration_s - sim.averaging_from_s) / 40.0;
    const json* sample = find(averaging, "sample");
    sim.sample_s = sample ? positive(*sample, p + "/averaging/sample", Dimension::time) : sim.block_s / 25.0;
    sim.profile_bin_m = 2.0 * scene.particle_radius_m.value_or(0.0);
    sim.profile_top_m = sim.box_height_m;
    if (const json* x = find(o, "profile")) {
      const json& profile = object(*x, p + "/profile", {"bin", "top"});
      if (const json* b = find(profile, "bin")) sim.profile_bin_m = positive(*b, p + "/profile/bin", Dimension::length);
      if (const json* t = find(profile, "top")) sim.profile_top_m = positive(*t, p + "/profile/top", Dimension::length);
    }
    if (const json* x = find(o, "size_classes")) {
      sim.size_classes = static_cast<int>(integer(*x, p + "/size_classes", 1, 64));
    }
    if (const json* x = find(o, "radius_binning")) {
      sim.radius_binning = choice(*x, p + "/radius_binning", {"snap", "continuous"}) == 0 ? RadiusBinning::snap
                                                                                          : RadiusBinning::continuous;
    }
    if (const json* x = find(o, "steps_per_collision")) {
      sim.steps_per_collision = positive(*x, p + "/steps_per_collision", Dimension::dimensionless);
    }
    if (const json* x = find(o, "reference_impact_speed")) {
      sim.reference_impact_speed_m_s = positive(*x, p + "/reference_impact_speed", Dimension::speed);
    } else if (scene.impact_speeds) {
      sim.reference_impact_speed_m_s = scene.impact_speeds->max_m_s;
    } else {
      fail(p,
           "missing \"reference_impact_speed\" (it sets the timestep), and /impact_speeds is not given to "
           "take its max from");
    }
    if (scene.criterion) sim.end_criterion = *scene.criterion;
    if (const json* x = find(o, "end_criterion")) {
      sim.end_criterion =
          choice(*x, p + "/end_criterion", {"force", "overlap"}) == 0 ? EndCriterion::force : EndCriterion::overlap;
      if (scene.criterion && sim.end_criterion != *scene.criterion) {
        fail(p + "/end_criterion", "= \"" + std::string(to_string(sim.end_criterion)) +
                                       "\" contradicts /criterion = \"" + to_string(*scene.criterion) +
                                       "\": give one of them");
      }
    }
    if (const json* x = find(o, "seed")) {
      sim.seed = static_cast<unsigned long long>(integer(*x, p + "/seed", 0, 1LL << 53));
    }
    return sim;
  }

  LabLimits lab(const json& v) const {
    const json& o = object(v, "/lab",
                           {"alpha", "max_length", "min_particle_radius", "max_particle_radius", "centrifuge_factor",
                            "time_factor", "centrifuge_radius", "particle_count"});
    LabLimits lab;
    if (const json* x = find(o, "centrifuge_radius")) {
      lab.centrifuge_radius_m = positive(*x, "/lab/centrifuge_radius", Dimension::length);
    }
    if (const json* x = find(o, "particle_count")) {
      lab.particle_count = integer(*x, "/lab/particle_count", 1, 1000000000000LL);
    }
    if (const json* x = find(o, "alpha")) lab.alpha = positive(*x, "/lab/alpha", Dimension::dimensionless);
    if (const json* x = find(o, "max_length")) lab.max_length_m = positive(*x, "/lab/max_length", Dimension::length);
    if (const json* x = find(o, "min_particle_radius")) {
      lab.min_particle_radius_m = positive(*x, "/lab/min_particle_radius", Dimension::length);
    }
    if (const json* x = find(o, "max_particle_radius")) {
      lab.max_particle_radius_m = positive(*x, "/lab/max_particle_radius", Dimension::length);
    }
    if (const json* x = find(o, "time_factor")) {
      lab.time_factor = positive(*x, "/lab/time_factor", Dimension::dimensionless);
    }
    if (const json* x = find(o, "centrifuge_factor")) {
      if (x->is_object()) {
        const json& n = object(*x, "/lab/centrifuge_factor", {"min", "max"});
        lab.centrifuge_min = positive(required(n, "/lab/centrifuge_factor", "min", "a number >= 1"),
                                      "/lab/centrifuge_factor/min", Dimension::dimensionless);
        lab.centrifuge_max = positive(required(n, "/lab/centrifuge_factor", "max", "a number >= min"),
                                      "/lab/centrifuge_factor/max", Dimension::dimensionless);
        if (lab.centrifuge_min < 1.0) {
          fail("/lab/centrifuge_factor/min", "= " + show(n["min"]) + " is out of range: must be >= 1");
        }
        if (lab.centrifuge_max < lab.centrifuge_min) {
          fail("/lab/centrifuge_factor/max", "= " + show(n["max"]) + " is below min");
        }
      } else {
        const double n = positive(*x, "/lab/centrifuge_factor", Dimension::dimensionless);
        if (n < 1.0) fail("/lab/centrifuge_factor", "= " + show(*x) + " is out of range: must be >= 1");
        lab.centrifuge_min = lab.centrifuge_max = n;
      }
    }
    return lab;
  }

  const MaterialResolver& resolver_;
};

}  // namespace

Scene parse_scene(const std::string& text, const MaterialResolver& resolver, const std::string& origin) {
  const std::string prefix = origin.empty() ? "" : origin + ": ";
  try {
    json doc;
    try {
      doc = detail::parse_json_checked(text);
    } catch (const json::parse_error& e) {
      // nlohmann's message already names the line and column; drop its "[json.exception...]" tag.
      std::string what = e.what();
      if (const auto tag_end = what.find("] "); what.rfind("[json.exception", 0) == 0 && tag_end != std::string::npos) {
        what = what.substr(tag_end + 2);
      }
      throw InputError("(document root): malformed JSON: " + what);
    } catch (const json::out_of_range& e) {  // e.g. a number that overflows a double
      std::string what = e.what();
      if (const auto tag_end = what.find("] "); tag_end != std::string::npos) what = what.substr(tag_end + 2);
      throw InputError("(document root): malformed JSON: " + what);
    }
    return Reader(resolver).read(doc);
  } catch (const InputError& e) {
    throw InputError(prefix + e.what(), e.field());
  } catch (const json::exception& e) {
    // Type errors the reader did not anticipate still name the document; never a crash.
    throw InputError(prefix + "invalid scene: " + e.what());
  }
}

Scene load_scene(const std::string& path, const MaterialResolver& resolver) {
  return parse_scene(read_input_file(path, "scene file", kMaxSceneFileBytes), resolver, path);
}

}  // namespace grainscale
