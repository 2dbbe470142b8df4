// Damping calibration: weighted least squares for ln A through eps(beta) (see calibration.hpp).
#include "grainscale/calibration.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "grainscale/error.hpp"
#include "grainscale/numeric_format.hpp"

namespace grainscale {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// chi^2 as a function of theta = ln A, with the bookkeeping the report needs.
class Chi2 {
 public:
  Chi2(const ContactPair& pair, const std::vector<RestitutionMeasurement>& data, const DampingFitOptions& options,
       bool weighted)
      : data_(data), criterion_(options.criterion), evaluator_(options.model), weighted_(weighted) {
    kappa_over_mass_ = pair.kappa_n_m1_5 / pair.effective_mass_kg;
  }

  double beta(double theta, std::size_t i) const {
    return beta_of(std::exp(theta), kappa_over_mass_, data_[i].impact_speed_m_s);
  }
  double sigma(std::size_t i) const { return weighted_ ? *data_[i].uncertainty : 1.0; }

  /// eps(beta_i(theta)); NaN when the solver could not finish (the message is kept).
  double restitution(double theta, std::size_t i) {
    const CollisionEstimate e = evaluator_.evaluate(beta(theta, i), criterion_);
    ++collision_evaluations_;
    (e.source == RestitutionModel::Source::solver ? used_solver_ : used_master_curve_) = true;
    if (!e.ended) {
      last_failure_ = e.message;
      return std::numeric_limits<double>::quiet_NaN();
    }
    return e.values.restitution;
  }

  /// +inf when some eps cannot be computed: such an A can never be the optimum.
  double operator()(double theta) {
    ++evaluations_;
    double sum = 0.0;
    for (std::size_t i = 0; i < data_.size(); ++i) {
      const double eps = restitution(theta, i);
      if (!std::isfinite(eps)) return kInf;
      const double r = (data_[i].restitution - eps) / sigma(i);
      sum += r * r;
    }
    return sum;
  }

  CollisionEstimate estimate(double theta, std::size_t i) {
    ++collision_evaluations_;
    return evaluator_.evaluate(beta(theta, i), criterion_);
  }

  int evaluations() const { return evaluations_; }
  long collision_evaluations() const { return collision_evaluations_; }
  const std::string& last_failure() const { return last_failure_; }
  std::string source() const {
    if (used_solver_ && used_master_curve_) return "master_curve+solver";
    return used_solver_ ? "solver" : "master_curve";
  }

 private:
  const std::vector<RestitutionMeasurement>& data_;
  EndCriterion criterion_;
  CollisionEvaluator evaluator_;
  bool weighted_;
  double kappa_over_mass_ = 0.0;
  int evaluations_ = 0;
  long collision_evaluations_ = 0;
  bool used_solver_ = false, used_master_curve_ = false;
  std::string last_failure_;
};

bool all_weighted(const std::vector<RestitutionMeasurement>& data) {
  const auto n = std::count_if(data.begin(), data.end(), [](const auto& m) { return m.uncertainty.has_value(); });
  if (n != 0 && static_cast<std::size_t>(n) != data.size()) {
    throw InputError("uncertainty: " + std::to_string(n) + " of " + std::to_string(data.size()) +
                     " measurements have one: give an uncertainty for every measurement or for none");
  }
  return n != 0;
}

double max_speed(const std::vector<RestitutionMeasurement>& data) {
  double g = 0.0;
  for (const auto& m : data) g = std::max(g, m.impact_speed_m_s);
  return g;
}

// Default bounds: A where the largest beta (at the largest speed) reaches the given beta.
double damping_for_beta(double beta, double kappa_over_mass, double speed) {
  return beta / beta_of(1.0, kappa_over_mass, speed);
}

struct Minimum {
  double theta = 0.0;
  double chi2 = kInf;
  DampingFitStatus status = DampingFitStatus::converged;
};

// Why a scan and then NLopt's BOBYQA, and not a local method alone: chi^2(ln A) is flat far from
// the optimum on both sides (eps -> 1 for tiny A, eps -> 0 or a constant for huge A), and the
// default bounds span ~13 decades, so a local method started at an arbitrary point can stall on
// a plateau. A scan of 8 points per decade (cheap: ~100 x N master-curve evaluations; docs/PERFORMANCE.md)
// brackets the minimum between two grid neighbours; eps(beta) is monotonic, so chi^2 has a single
// minimum at that resolution for data the model can describe. Inside the bracket chi^2 is close
// to a parabola in ln A (the model is nearly linear over the bracket), which BOBYQA's quadratic
// model captures exactly: it converges in ~20 evaluations to 1e-10 in ln A, derivative-free (no
// derivative of eps(beta) is available from the master curve or CVODE), and it honours the bounds.
// NLopt has no 1-D Brent method; BOBYQA in 1-D is its nearest equivalent.
Minimum minimise(Chi2& chi2, double theta_lo, double theta_hi, const DampingFitOptions& options) {
  const double per_decade = 8.0;
  const int intervals = std::max(16, static_cast<int>(std::ceil((theta_hi - theta_lo) / std::log(10.0) * per_decade)));
  const double step = (theta_hi - theta_lo) / intervals;
  Minimum best;
  int best_k = 0;
  for (int k = 0; k <= intervals; ++k) {
    const double theta = k == intervals ? theta_hi : theta_lo + k * step;
    const double f = chi2(theta);
    if (f < best.chi2) {
      best = {theta, f, DampingFitStatus::converged};
      best_k = k;
    }
  }
  if (!std::isfinite(best.chi2)) {
    throw SolverError(
        "fit-damping: restitution could not be computed anywhere between A = " + format_number(std::exp(theta_lo)) +
        " and " + format_number(std::exp(theta_hi)) + " s: " + chi2.last_failure());
  }
  const double lo = best_k == 0 ? theta_lo : theta_lo + (best_k - 1) * step;
  const double hi = best_k == intervals ? theta_hi : std::min(theta_hi, theta_lo + (best_k + 1) * step);

  nlopt::opt opt(nlopt::LN_BOBYQA, 1);  // nlopt::opt owns the nlopt_opt handle (RAII)
  opt.set_lower_bounds(std::vector<double>{lo});
  opt.set_upper_bounds(std::vector<double>{hi});
  opt.set_xtol_abs(options.log_damping_tol);
  opt.set_maxeval(options.max_evaluations);
  opt.set_initial_step(std::vector<double>{0.25 * (hi - lo)});
  struct Context {
    Chi2* chi2;
    Minimum* best;
  } context{&chi2, &best};
  opt.set_min_objective(
      [](const std::vector<double>& x, std::vector<double>&, void* data) {
        auto* c = static_cast<Context*>(data);
        const double f = (*c->chi2)(x[0]);
        if (f < c->best->chi2) *c->best = {x[0], f, DampingFitStatus::converged};
        // BOBYQA's quadratic model cannot digest inf; a huge finite value keeps it away.
        return std::isfinite(f) ? f : std::numeric_limits<double>::max() / 4;
      },
      &context);
  std::vector<double> x{best.theta};
  double f = 0.0;
  nlopt::result result = nlopt::FAILURE;
  try {
    result = opt.optimize(x, f);
  } catch (const nlopt::roundoff_limited&) {
    result = nlopt::ROUNDOFF_LIMITED;  // chi^2 resolved to round-off: the best point is the answer
  } catch (const std::bad_alloc&) {
    throw;
  } catch (const std::exception& e) {
    throw SolverError(std::string("fit-damping: NLopt BOBYQA failed: ") + e.what());
  }
  if (result == nlopt::MAXEVAL_REACHED) best.status = DampingFitStatus::evaluation_limit;
  // On a bound of the search range: the minimum may lie beyond it.
  const double near = std::max(10.0 * options.log_damping_tol, 1e-8);
  if (best.theta - theta_lo <= near) best.status = DampingFitStatus::at_lower_bound;
  if (theta_hi - best.theta <= near) best.status = DampingFitStatus::at_upper_bound;
  return best;
}

// Wilson-Hilferty: chi^2/dof^(1/3) is nearly normal; |z| > 3.09 is a two-sided p below 0.002.
double chi2_z_score(double chi2, int dof) {
  const double k = dof;
  return (std::cbrt(chi2 / k) - (1.0 - 2.0 / (9.0 * k))) / std::sqrt(2.0 / (9.0 * k));
}

double sound_speed_m_s(const ElasticMaterial& m) { return std::sqrt(m.youngs_modulus_pa / m.density_kg_m3); }

}  // namespace

void DampingFitOptions::validate() const {
  model.validate();
  auto check_bound = [](const std::optional<double>& v, const char* field) {
    if (v && !(std::isfinite(*v) && *v > 0.0)) {
      throw InputError(std::string(field) + " = " + format_number(*v) +
                       " s is out of range: must be a finite number > 0");
    }
  };
  check_bound(min_damping_s, "min_damping_s");
  check_bound(max_damping_s, "max_damping_s");
  if (min_damping_s && max_damping_s && !(*min_damping_s < *max_damping_s)) {
    throw InputError("min_damping_s = " + format_number(*min_damping_s) + " s is out of range: must be below " +
                     "max_damping_s = " + format_number(*max_damping_s) + " s");
  }
  if (!(log_damping_tol >= 1e-14 && log_damping_tol <= 1e-2)) {
    throw InputError("log_damping_tol = " + format_number(log_damping_tol) +
                     " is out of range: must lie in [1e-14, 1e-2]");
  }
  if (max_evaluations < 10) {
    throw InputError("max_evaluations = " + std::to_string(max_evaluations) + " is out of range: must be >= 10");
  }
}

const char* to_string(DampingFitStatus status) {
  switch (status) {
    case DampingFitStatus::converged: return "converged";
    case DampingFitStatus::at_lower_bound: return "at_lower_bound";
    case DampingFitStatus::at_upper_bound: return "at_upper_bound";
    case DampingFitStatus::evaluation_limit: return "evaluation_limit";
  }
  return "converged";
}

DampingFitResult fit_damping(const Body& a, const Body& b, const std::vector<RestitutionMeasurement>& data,
                             const DampingFitOptions& options) {
  options.validate();
  if (data.size() < 2) {
    throw InputError("measurements: " + std::to_string(data.size()) +
                     " given: need at least 2 to fit A and estimate its uncertainty");
  }
  for (const auto& m : data) m.validate();
  const bool weighted = all_weighted(data);
  const ContactPair pair = make_contact(a, b);  // the bodies' own A plays no part
  const double kappa_over_mass = pair.kappa_n_m1_5 / pair.effective_mass_kg;

  DampingFitResult r;
  r.criterion = options.criterion;
  r.weighted = weighted;
  const double g_max = max_speed(data);
  r.min_damping_s =
      options.min_damping_s.value_or(damping_for_beta(DampingFitOptions::default_min_beta, kappa_over_mass, g_max));
  // Just inside the table, so that exp(ln A) round-off never steps beyond it.
  r.max_damping_s =
      options.max_damping_s.value_or(damping_for_beta(master_curve_beta_max() * (1.0 - 1e-9), kappa_over_mass, g_max));
  if (!(r.min_damping_s < r.max_damping_s)) {
    throw InputError("min_damping_s = " + format_number(r.min_damping_s) + " s is out of range: must be below " +
                     "max_damping_s = " + format_number(r.max_damping_s) + " s");
  }
  const double theta_lo = std::log(r.min_damping_s);
  const double theta_hi = std::log(r.max_damping_s);

  Chi2 chi2(pair, data, options, weighted);
  const Minimum best = minimise(chi2, theta_lo, theta_hi, options);
  r.status = best.status;
  r.damping_s = std::exp(best.theta);
  r.chi2 = best.chi2;
  r.dof = static_cast<int>(data.size()) - 1;
  r.reduced_chi2 = r.chi2 / r.dof;

  // Linearised covariance: J_i = d r_i / d theta by a central difference (h = 1e-4 in ln A:
  // truncation ~h^2 ~ 1e-8 relative, round-off ~ 1e-10 / h ~ 1e-6 relative; both negligible
  // for an uncertainty), one-sided at a bound.
  const double h = 1e-4;
  const double t_minus = std::max(best.theta - h, theta_lo);
  const double t_plus = std::min(best.theta + h, theta_hi);
  double curvature = 0.0;  // sum J_i^2 = (1/2) d^2 chi^2 / d theta^2 (Gauss-Newton)
  r.points.reserve(data.size());
  for (std::size_t i = 0; i < data.size(); ++i) {
    const CollisionEstimate at = chi2.estimate(best.theta, i);
    if (!at.ended) {
      throw SolverError("fit-damping: restitution at the fitted A = " + format_number(r.damping_s) +
                        " s could not be computed for " + data[i].label + ": " + at.message);
    }
    const double slope = (chi2.restitution(t_plus, i) - chi2.restitution(t_minus, i)) / (t_plus - t_minus);
    const double j = -slope / chi2.sigma(i);
    curvature += j * j;
    DampingFitPoint p;
    p.measurement = data[i];
    p.fitted_restitution = at.values.restitution;
    p.residual = data[i].restitution - p.fitted_restitution;
    p.normalized_residual = p.residual / chi2.sigma(i);
    p.beta = chi2.beta(best.theta, i);
    const CollisionScales scales = collision_scales(make_contact(a, b, r.damping_s), data[i].impact_speed_m_s);
    p.duration_s = at.values.duration * scales.tau0_s;
    r.points.push_back(std::move(p));
  }
  const double scale2 = weighted ? 1.0 : r.reduced_chi2;
  r.log_damping_uncertainty = std::isfinite(curvature) && curvature > 0.0 ? std::sqrt(scale2 / curvature) : kInf;
  r.damping_uncertainty_s = r.damping_s * r.log_damping_uncertainty;
  r.uncertainty_rule =
      weighted ? "linearised covariance with the stated uncertainties as true one-sigma errors: "
                 "sigma(ln A)^2 = 1 / sum J_i^2, J_i = d((e_i - eps_i)/sigma_i)/d ln A"
               : "no uncertainties given: unweighted fit, linearised covariance scaled by the reduced chi^2: "
                 "sigma(ln A)^2 = (chi2 / dof) / sum J_i^2, J_i = d(e_i - eps_i)/d ln A";
  r.restitution_source = chi2.source();
  r.evaluations = chi2.evaluations();
  r.collision_evaluations = chi2.collision_evaluations();

  switch (r.status) {
    case DampingFitStatus::converged: break;
    case DampingFitStatus::at_lower_bound:
      r.message = "chi^2 is smallest at the lower bound A = " + format_number(r.min_damping_s) +
                  " s: the data are (nearly) elastic and do not determine A; lower --min-damping to search further";
      break;
    case DampingFitStatus::at_upper_bound:
      r.message = "chi^2 is smallest at the upper bound A = " + format_number(r.max_damping_s) +
                  " s: the data are more damped than the search range allows; raise --max-damping";
      break;
    case DampingFitStatus::evaluation_limit:
      r.message = "the refinement stopped at max_evaluations = " + std::to_string(options.max_evaluations) +
                  " before ln A was within " + format_number(options.log_damping_tol) + "; A is the best value found";
      break;
  }
  if (r.status != DampingFitStatus::converged) r.warnings.push_back(r.message);

  // Model validity (docs/model.md §2.9).
  double c = sound_speed_m_s(a.material);
  c = std::min(c, sound_speed_m_s(b.material));
  if (g_max / c > 0.01) {
    r.warnings.push_back("impact speed " + format_number(g_max) + " m/s / sound speed " + format_number(c) +
                         " m/s = " + format_number(g_max / c) + " > 0.01: outside the quasi-static Hertz model");
  }
  for (const auto& p : r.points) {
    if (r.damping_s > 0.1 * p.duration_s) {
      r.warnings.push_back(p.measurement.label + ": A = " + format_number(r.damping_s) + " s > 0.1 x collision time " +
                           format_number(p.duration_s) + " s, outside the viscoelastic model");
    }
  }
  if (weighted && r.dof >= 2) {
    const double z = chi2_z_score(r.chi2, r.dof);
    if (z > 3.09) {
      r.warnings.push_back("chi2 / dof = " + format_number(r.reduced_chi2) +
                           " is far above 1 (p < 0.001): the stated uncertainties are too small or the model does "
                           "not describe the data; the uncertainty of A, which uses them as true, is then too small");
    } else if (z < -3.09) {
      r.warnings.push_back("chi2 / dof = " + format_number(r.reduced_chi2) +
                           " is far below 1 (p < 0.001): the stated uncertainties look too large; the "
                           "uncertainty of A is then too large");
    }
  }
  return r;
}

std::optional<MaterialDampingFit> fit_material_damping(
    const Material& material, const std::vector<RestitutionRecord>& records,
    const std::function<std::optional<Material>(const std::string&)>& find) {
  // Groups of records that share one contact pair: (counterpart kind, counterpart, radius).
  struct Group {
    std::string kind, counterpart;
    double radius = 0.0;
    std::vector<const RestitutionRecord*> records;
  };
  std::vector<Group> groups;
  for (const RestitutionRecord& r : records) {
    if (!r.fittable() || r.counterpart_kind == "sphere") continue;  // a mixed sphere pair: A is not one material's
    if (r.counterpart_kind == "wall" && !find(r.counterpart)) continue;
    auto it = std::find_if(groups.begin(), groups.end(), [&](const Group& g) {
      return g.kind == r.counterpart_kind && g.counterpart == r.counterpart && g.radius == *r.radius_m;
    });
    if (it == groups.end()) {
      groups.push_back({r.counterpart_kind, r.counterpart, *r.radius_m, {}});
      it = groups.end() - 1;
    }
    it->records.push_back(&r);
  }
  if (groups.empty()) return std::nullopt;
  const Group& g = *std::max_element(groups.begin(), groups.end(), [](const Group& a, const Group& b) {
    return a.records.size() < b.records.size();
  });
  const ElasticMaterial sphere = material.to_elastic();
  const Body a = Body::sphere(sphere, g.radius);
  const Body b = g.kind == "same" ? a : Body::wall(find(g.counterpart)->to_elastic());
  std::vector<RestitutionMeasurement> data;
  for (const RestitutionRecord* r : g.records) {
    RestitutionMeasurement m;
    m.impact_speed_m_s = *r->impact_speed_m_s;
    m.restitution = r->restitution;
    m.uncertainty = r->restitution_uncertainty.value_or(kDefaultRestitutionSigma);
    m.label = material.name + ": " + r->source;
    data.push_back(m);
  }
  MaterialDampingFit out;
  out.material = material.name;
  out.measurements = data.size();
  if (data.size() == 1) {
    // One point determines A; fit_damping needs two, so the point is entered twice with sigma
    // sqrt(2) sigma: the sum of J^2 is then that of the single point, and so is sigma(ln A).
    data.push_back(data.front());
    for (RestitutionMeasurement& m : data) m.uncertainty = *m.uncertainty * std::sqrt(2.0);
    out.flag = "single_point";
  }
  DampingFitOptions options;
  options.criterion = kDefaultEndCriterion;
  out.fit = fit_damping(a, b, data, options);
  if (out.measurements == 1) out.fit.points.resize(1);
  if (out.measurements > 2 && out.fit.reduced_chi2 > kInconsistentReducedChi2) out.flag = "inconsistent";
  char chi[32];
  std::snprintf(chi, sizeof chi, "%.3g", out.fit.reduced_chi2);
  out.source = "[D] fit of " + std::to_string(out.measurements) + " restitution measurement" +
               (out.measurements == 1 ? "" : "s") + " of materials_db/restitution.csv (" +
               (g.kind == "same" ? std::string("equal spheres") : "a sphere on a wall of " + g.counterpart) +
               ", R = " + format_number(g.radius) + " m; force end" +
               (out.measurements > 1 ? ", chi2/dof = " + std::string(chi) : std::string(", single point")) +
               ") by tools/fit_shipped_damping.cpp; data: " + g.records.front()->source;
  return out;
}

}  // namespace grainscale
