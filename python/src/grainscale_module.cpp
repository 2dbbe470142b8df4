// The C++ half of the Python module `grainscale` (docs/python.md): thin pybind11 bindings over the
// library. Documents are rendered by the library's own JSON renderers (collision_report.hpp,
// similarity_report.hpp, report.hpp, material_reports.hpp, calibration_report.hpp) and handed to
// Python as text, which python/grainscale/__init__.py parses with json.loads: no key list lives
// here. The GIL is released around every solve, search and fit.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grainscale/calibration.hpp"
#include "grainscale/calibration_report.hpp"
#include "grainscale/collision_report.hpp"
#include "grainscale/error.hpp"
#include "grainscale/master_curve.hpp"
#include "grainscale/material_reports.hpp"
#include "grainscale/materials.hpp"
#include "grainscale/matcher.hpp"
#include "grainscale/plan.hpp"
#include "grainscale/report.hpp"
#include "grainscale/resolver.hpp"
#include "grainscale/scene.hpp"
#include "grainscale/similarity.hpp"
#include "grainscale/similarity_report.hpp"
#include "grainscale/version.hpp"

namespace py = pybind11;
using namespace grainscale;

namespace {

// ---- arguments -------------------------------------------------------------------------------

EndCriterion criterion_of(const std::string& name, const char* argument = "criterion") {
  if (name == "force") return EndCriterion::force;
  if (name == "overlap") return EndCriterion::overlap;
  throw InputError(std::string(argument) + " = '" + name + "' is not an end criterion; allowed: force, overlap");
}

// criterion=None: the scene's /criterion, else the one default (the CLI's rule, cli_support.hpp).
EndCriterion criterion_for(const std::optional<std::string>& name, const Scene& scene) {
  if (name) return criterion_of(*name);
  return scene.criterion.value_or(kDefaultEndCriterion);
}

RestitutionModel restitution_model_of(const std::string& name) {
  RestitutionModel m;
  if (name == "master-curve" || name == "master_curve") m.source = RestitutionModel::Source::master_curve;
  else if (name == "solver") m.source = RestitutionModel::Source::solver;
  else if (name == "automatic" || name == "auto") m.source = RestitutionModel::Source::automatic;
  else throw InputError("restitution = '" + name + "' is not allowed: automatic, master_curve or solver");
  return m;
}

IntegrationMethod method_of(const std::string& name) {
  if (name == "adams") return IntegrationMethod::adams;
  if (name == "bdf") return IntegrationMethod::bdf;
  if (name == "adams-bdf" || name == "adams_then_bdf") return IntegrationMethod::adams_then_bdf;
  if (name == "auto" || name == "automatic") return IntegrationMethod::automatic;
  throw InputError("method = '" + name + "' is not allowed: auto, adams, bdf or adams_then_bdf");
}

// ---- materials -------------------------------------------------------------------------------

struct Database {
  std::shared_ptr<const MaterialDatabase> db;
};

Database open_database(const std::optional<std::string>& path) {
  MaterialDatabaseOptions options;
  options.user_db_path = default_user_db_path(path);
  return Database{std::make_shared<const MaterialDatabase>(options)};
}

std::string list_json(const Database& d, const std::optional<std::string>& category,
                      const std::optional<std::string>& origin) {
  MaterialFilter filter;
  filter.category = category;
  if (origin) {
    if (*origin == "shipped") filter.origin = MaterialOrigin::shipped;
    else if (*origin == "user") filter.origin = MaterialOrigin::user;
    else throw InputError("origin = '" + *origin + "' is not allowed: shipped or user");
  }
  filter.validate();
  return materials_to_json(d.db->list(filter));
}

std::string show_json(const Database& d, const std::string& name) {
  const Material m = d.db->get(name);
  return material_details_json(m, d.db->restitution_measurements(m.name));
}

std::string search_json(const Database& d, double elastic_constant_m2_s2, std::optional<double> tolerance,
                        std::size_t top) {
  const auto matches = d.db->search_by_elastic_constant(elastic_constant_m2_s2, tolerance, top);
  return elastic_search_json(elastic_constant_m2_s2, tolerance, matches, materials_without_poisson_ratio(*d.db));
}

// ---- scenes ----------------------------------------------------------------------------------

struct SceneHandle {
  Scene scene;
  Database db;
  bool default_scene = false;
};

SceneHandle load_scene_file(const std::string& path, const Database& d) {
  return SceneHandle{load_scene(path, database_material_resolver(d.db)), d, false};
}

SceneHandle parse_scene_text(const std::string& text, const Database& d, const std::string& origin) {
  return SceneHandle{parse_scene(text, database_material_resolver(d.db), origin), d, false};
}

SceneHandle default_scene(const Database& d) {
  return SceneHandle{parse_scene(default_plan_scene_json(), database_material_resolver(d.db),
                                 "(embedded default scene)"),
                     d, true};
}

std::string scale_json(const SceneHandle& s, std::optional<double> alpha, std::optional<double> centrifuge,
                       std::optional<double> time_factor, const std::optional<std::string>& criterion) {
  ScaleOverrides overrides;
  overrides.alpha = alpha;
  overrides.centrifuge_factor = centrifuge;
  overrides.time_factor = time_factor;
  SimilarityOptions options;
  options.criterion = criterion_for(criterion, s.scene);
  py::gil_scoped_release release;
  return similarity_report_json(s.scene, analyse_similarity(s.scene, overrides, options));
}

struct RankingArgs {
  std::optional<std::string> category;
  std::string restitution;
  std::optional<std::string> criterion;
  int samples;
  unsigned long long seed;
  double tolerance;
};

MatchOptions match_options(const RankingArgs& a, const Scene& scene) {
  MatchOptions options;
  options.category = a.category;
  options.restitution = restitution_model_of(a.restitution);
  options.criterion = criterion_for(a.criterion, scene);
  options.uncertainty_samples = a.samples;
  options.uncertainty_seed = a.seed;
  options.tolerance = a.tolerance;
  return options;
}

std::string match_json(const SceneHandle& s, std::size_t top, const RankingArgs& a) {
  const MatchOptions options = match_options(a, s.scene);
  py::gil_scoped_release release;
  const MatchResult result = match_materials(s.scene, *s.db.db, options);
  return render_match(s.scene, result, top, true);
}

struct PlanHandle {
  std::shared_ptr<const Plan> plan;
  std::string render(const std::string& format) const {
    const std::optional<ReportFormat> f = report_format_from_string(format);
    if (!f) throw InputError("format = '" + format + "' is not a report format; allowed: text, json, markdown, html");
    py::gil_scoped_release release;
    return render_plan(*plan, *f);
  }
};

PlanHandle make_plan_handle(const SceneHandle& s, std::size_t top, int frames_per_collision, const RankingArgs& a) {
  PlanOptions options;
  options.top = top;
  options.frames_per_collision = frames_per_collision;
  options.match = match_options(a, s.scene);
  py::gil_scoped_release release;
  return PlanHandle{std::make_shared<const Plan>(make_plan(s.scene, *s.db.db, options, s.default_scene))};
}

// ---- collisions ------------------------------------------------------------------------------

struct BodyArgs {
  std::optional<std::string> material;
  std::optional<double> youngs_modulus_pa, poisson_ratio, density_kg_m3, damping_s, radius_m, yield_strength_pa;
};

// A database row supplies what the keywords leave out; `prefix` ("" or "partner.") names the keyword.
ElasticMaterial elastic_of(BodyArgs& b, const std::optional<Database>& d, const std::string& prefix) {
  if (b.material) {
    const Material m = d->db->get(*b.material);
    if (!b.youngs_modulus_pa) b.youngs_modulus_pa = m.youngs_modulus_pa;
    if (!b.poisson_ratio) b.poisson_ratio = m.poisson_ratio;
    if (!b.density_kg_m3) b.density_kg_m3 = m.density_kg_m3;
    if (!b.damping_s) b.damping_s = m.damping_s;
    if (!b.yield_strength_pa) b.yield_strength_pa = m.yield_strength_pa;
  }
  auto need = [&](const std::optional<double>& v, const char* name) {
    if (!v) throw InputError(prefix + name + " is required (give " + prefix + "material=NAME, or beta=)");
    return *v;
  };
  ElasticMaterial e;
  e.youngs_modulus_pa = need(b.youngs_modulus_pa, "youngs_modulus_pa");
  e.poisson_ratio = need(b.poisson_ratio, "poisson_ratio");
  e.density_kg_m3 = need(b.density_kg_m3, "density_kg_m3");
  e.damping_s = b.damping_s;
  e.validate(prefix);
  return e;
}

std::vector<EndCriterion> criteria_of(const std::string& name) {
  if (name == "both") return {EndCriterion::overlap, EndCriterion::force};
  return {criterion_of(name)};
}

std::string collide_json(std::optional<double> beta, BodyArgs b1, BodyArgs b2, bool wall, std::optional<double> speed,
                         const std::string& criterion, const std::string& method, double rel_tol, long max_steps,
                         const std::optional<std::string>& db) {
  CollisionRequest request;
  request.beta = beta;
  request.criteria = criteria_of(criterion);
  request.options.method = method_of(method);
  request.options.rel_tol = rel_tol;
  request.options.max_steps = max_steps;
  if (!beta) {
    std::optional<Database> d;
    if (b1.material || b2.material) d = open_database(db);
    // Body 2 is body 1's material unless given.
    if (!b2.material) {
      if (!b2.youngs_modulus_pa) b2.youngs_modulus_pa = b1.youngs_modulus_pa;
      if (!b2.poisson_ratio) b2.poisson_ratio = b1.poisson_ratio;
      if (!b2.density_kg_m3) b2.density_kg_m3 = b1.density_kg_m3;
      if (!b2.damping_s) b2.damping_s = b1.damping_s;
      if (!b2.yield_strength_pa) b2.yield_strength_pa = b1.yield_strength_pa;
      b2.material = b1.material;
    }
    const ElasticMaterial m1 = elastic_of(b1, d, ""), m2 = elastic_of(b2, d, "partner.");
    if (!b1.radius_m) throw InputError("radius_m is required (or give beta=)");
    request.body1 = Body::sphere(m1, *b1.radius_m);
    if (wall && b2.radius_m) throw InputError("partner.radius_m cannot be combined with wall=True");
    request.body2 = wall ? Body::wall(m2) : Body::sphere(m2, b2.radius_m.value_or(*b1.radius_m));
    if (!speed) throw InputError("impact_speed_m_s is required (or give beta=)");
    request.impact_speed_m_s = *speed;
    request.limits.yield_strength1_pa = b1.yield_strength_pa;
    request.limits.yield_strength2_pa = b2.yield_strength_pa;
  }
  py::gil_scoped_release release;
  return collision_report_json(run_collisions(request));
}

// ---- master curve ----------------------------------------------------------------------------

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// The library's message, prefixed with the element's index.
[[noreturn]] void rethrow_at(std::size_t i, std::size_t n, const InputError& e) {
  if (n == 1) throw e;
  throw InputError("beta[" + std::to_string(i) + "]: " + e.what());
}

py::array restitution_array(const DoubleArray& beta, const std::string& criterion) {
  const EndCriterion c = criterion_of(criterion);
  py::array_t<double> out(beta.request().shape);
  const double* in = beta.data();
  double* o = out.mutable_data();
  const std::size_t n = static_cast<std::size_t>(beta.size());
  {
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < n; ++i) {
      try {
        o[i] = master_curve_restitution(in[i], c);
      } catch (const InputError& e) {
        rethrow_at(i, n, e);
      }
    }
  }
  return std::move(out);
}

py::dict master_curve_arrays(const DoubleArray& beta, const std::string& criterion) {
  const EndCriterion c = criterion_of(criterion);
  const auto shape = beta.request().shape;
  py::array_t<double> eps(shape), dissipated(shape), duration(shape), overlap(shape);
  const double* in = beta.data();
  double *e = eps.mutable_data(), *d = dissipated.mutable_data(), *s = duration.mutable_data(),
         *x = overlap.mutable_data();
  const std::size_t n = static_cast<std::size_t>(beta.size());
  {
    py::gil_scoped_release release;
    for (std::size_t i = 0; i < n; ++i) {
      try {
        const MasterCurvePoint p = master_curve(in[i], c);
        e[i] = p.restitution;
        d[i] = p.dissipated_fraction;
        s[i] = p.duration;
        x[i] = p.max_overlap;
      } catch (const InputError& err) {
        rethrow_at(i, n, err);
      }
    }
  }
  py::dict result;
  result["restitution"] = eps;
  result["dissipated_fraction"] = dissipated;
  result["duration"] = duration;
  result["max_overlap"] = overlap;
  return result;
}

// ---- calibration -----------------------------------------------------------------------------

std::string fit_damping_json(const std::vector<double>& speeds, const std::vector<double>& restitutions,
                             const std::optional<std::vector<double>>& sigma, BodyArgs body,
                             std::optional<double> radius2, bool wall, const std::string& criterion,
                             const std::string& model, std::optional<double> min_damping,
                             std::optional<double> max_damping, const std::optional<std::string>& db) {
  if (speeds.size() != restitutions.size() || (sigma && sigma->size() != speeds.size())) {
    throw InputError("speeds, restitutions and sigma must have the same length (" + std::to_string(speeds.size()) +
                     ", " + std::to_string(restitutions.size()) +
                     (sigma ? ", " + std::to_string(sigma->size()) : std::string()) + ")");
  }
  std::vector<RestitutionMeasurement> data(speeds.size());
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    data[i].impact_speed_m_s = speeds[i];
    data[i].restitution = restitutions[i];
    if (sigma) data[i].uncertainty = (*sigma)[i];
    data[i].label = "point " + std::to_string(i);
  }
  std::optional<Database> d;
  if (body.material) d = open_database(db);
  body.damping_s = 0.0;  // the fit ignores the bodies' own A
  const ElasticMaterial m = elastic_of(body, d, "");
  if (!body.radius_m) throw InputError("radius_m is required: the radius of the sphere(s) in m");
  if (wall && radius2) throw InputError("radius2_m cannot be combined with wall=True");
  const Body a = Body::sphere(m, *body.radius_m);
  const Body b = wall ? Body::wall(m) : Body::sphere(m, radius2.value_or(*body.radius_m));
  DampingFitOptions options;
  options.criterion = criterion_of(criterion);
  options.model.source = restitution_model_of(model).source;
  options.min_damping_s = min_damping;
  options.max_damping_s = max_damping;
  DampingFitContext context;
  context.material = body.material;
  context.partner_is_wall = wall;
  py::gil_scoped_release release;
  const DampingFitResult fit = grainscale::fit_damping(a, b, data, options);
  return damping_fit_json(fit, make_contact(a, b), context);
}

// ---- exceptions ------------------------------------------------------------------------------

// Python classes: Error(Exception); InputError(Error, ValueError); ComputationError(Error,
// RuntimeError) for a plain grainscale::Error; DatabaseError and SolverError subclass it.
PyObject* new_exception(py::module_& m, const char* name, PyObject* bases, const char* doc) {
  const std::string qualified = std::string("grainscale.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases, nullptr);
  if (!type) throw py::error_already_set();
  m.add_object(name, py::handle(type));
  return type;
}

void register_exceptions(py::module_& m) {
  static PyObject* error = new_exception(m, "Error", PyExc_Exception, "Base of every grainscale error.");
  static PyObject* input =
      new_exception(m, "InputError", py::make_tuple(py::handle(error), py::handle(PyExc_ValueError)).release().ptr(),
                    "Bad input: the message names the field, the value and what is allowed.");
  static PyObject* computation =
      new_exception(m, "ComputationError",
                    py::make_tuple(py::handle(error), py::handle(PyExc_RuntimeError)).release().ptr(),
                    "A failure while computing (I/O, solver, database).");
  static PyObject* database =
      new_exception(m, "DatabaseError", computation, "A materials database could not be opened, read or written.");
  static PyObject* solver = new_exception(m, "SolverError", computation, "A numerical solver failed.");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input, e.what());
    } catch (const DatabaseError& e) {
      PyErr_SetString(database, e.what());
    } catch (const SolverError& e) {
      PyErr_SetString(solver, e.what());
    } catch (const Error& e) {
      PyErr_SetString(computation, e.what());
    }
  });
}

}  // namespace

PYBIND11_MODULE(_grainscale, m) {
  m.doc() = "C++ core of the grainscale Python module; use the package `grainscale` (docs/python.md).";
  m.attr("__version__") = grainscale::kVersion;  // generated from project(VERSION) (version.hpp)
  register_exceptions(m);

  py::class_<Database>(m, "_Database").def(py::init(&open_database), py::arg("db") = std::nullopt);
  m.def("_list_json", &list_json, py::arg("db"), py::arg("category") = std::nullopt, py::arg("origin") = std::nullopt);
  m.def("_show_json", &show_json, py::arg("db"), py::arg("name"));
  m.def("_search_json", &search_json, py::arg("db"), py::arg("elastic_constant_m2_s2"),
        py::arg("tolerance") = std::nullopt, py::arg("top") = 10);

  py::class_<SceneHandle>(m, "_Scene")
      .def_property_readonly("name", [](const SceneHandle& s) { return s.scene.name; })
      .def_property_readonly("is_default", [](const SceneHandle& s) { return s.default_scene; })
      .def_property_readonly("impact_speeds_m_s", [](const SceneHandle& s) -> std::optional<std::pair<double, double>> {
        if (!s.scene.impact_speeds) return std::nullopt;
        return std::make_pair(s.scene.impact_speeds->min_m_s, s.scene.impact_speeds->max_m_s);
      });
  m.def("_load_scene", &load_scene_file, py::arg("path"), py::arg("db"));
  m.def("_parse_scene", &parse_scene_text, py::arg("text"), py::arg("db"), py::arg("origin"));
  m.def("_default_scene", &default_scene, py::arg("db"));
  m.def("_default_scene_json", [] { return default_plan_scene_json(); });

  m.def("_scale_json", &scale_json, py::arg("scene"), py::arg("alpha"), py::arg("centrifuge_factor"),
        py::arg("time_factor"), py::arg("criterion"));
  m.def("_match_json",
        [](const SceneHandle& s, std::size_t top, std::optional<std::string> category, std::string restitution,
           std::optional<std::string> criterion, int samples, unsigned long long seed, double tolerance) {
          return match_json(s, top, RankingArgs{category, restitution, criterion, samples, seed, tolerance});
        });
  py::class_<PlanHandle>(m, "_Plan").def("render", &PlanHandle::render, py::arg("format"));
  m.def("_make_plan", [](const SceneHandle& s, std::size_t top, int frames, std::optional<std::string> category,
                         std::string restitution, std::optional<std::string> criterion, int samples,
                         unsigned long long seed, double tolerance) {
    return make_plan_handle(s, top, frames, RankingArgs{category, restitution, criterion, samples, seed, tolerance});
  });

  m.def("_collide_json", [](std::optional<double> beta, BodyArgs b1, BodyArgs b2, bool wall,
                            std::optional<double> speed, const std::string& criterion, const std::string& method,
                            double rel_tol, long max_steps, const std::optional<std::string>& db) {
    return collide_json(beta, std::move(b1), std::move(b2), wall, speed, criterion, method, rel_tol, max_steps, db);
  });
  py::class_<BodyArgs>(m, "_Body")
      .def(py::init<>())
      .def_readwrite("material", &BodyArgs::material)
      .def_readwrite("youngs_modulus_pa", &BodyArgs::youngs_modulus_pa)
      .def_readwrite("poisson_ratio", &BodyArgs::poisson_ratio)
      .def_readwrite("density_kg_m3", &BodyArgs::density_kg_m3)
      .def_readwrite("damping_s", &BodyArgs::damping_s)
      .def_readwrite("radius_m", &BodyArgs::radius_m)
      .def_readwrite("yield_strength_pa", &BodyArgs::yield_strength_pa);
  m.attr("_default_rel_tol") = CollisionOptions{}.rel_tol;
  m.attr("_default_max_steps") = CollisionOptions{}.max_steps;
  m.attr("_default_samples") = MatchOptions{}.uncertainty_samples;
  m.attr("_default_seed") = MatchOptions{}.uncertainty_seed;
  m.attr("_default_tolerance") = MatchOptions{}.tolerance;
  m.attr("master_curve_beta_max") = master_curve_beta_max();

  m.def("_restitution", &restitution_array, py::arg("beta"), py::arg("criterion"));
  m.def("_restitution_scalar", [](double beta, const std::string& criterion) {
    return master_curve_restitution(beta, criterion_of(criterion));
  });
  m.def("_master_curve_point", [](double beta, const std::string& criterion) {
    const MasterCurvePoint p = master_curve(beta, criterion_of(criterion));
    return py::make_tuple(p.restitution, p.dissipated_fraction, p.duration, p.max_overlap);
  });
  m.def("_master_curve", &master_curve_arrays, py::arg("beta"), py::arg("criterion"));
  m.def("_fit_damping_json", &fit_damping_json);
}
