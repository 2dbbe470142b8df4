#include "grainscale/matcher.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <random>

#include "grainscale/contact.hpp"
#include "grainscale/error.hpp"
#include "grainscale/limits.hpp"
#include "grainscale/numeric_format.hpp"
#include "matcher_detail.hpp"
#include "grainscale/resolver.hpp"

namespace grainscale {
namespace {

// Bounds of a variable the scene leaves unbounded (lambda without gravity, one side of alpha):
// six decades either way, far beyond any lab, finite because the optimisers need a box.
constexpr double kOpenLower = 1e-6, kOpenUpper = 1e6;
// Stage 2 holds every stage-1 log-ratio to within this of its stage-1 value.
constexpr double kHoldTolerance = 1e-12;

std::string brief(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool is_stage_one(const Condition& c) {
  return c.property == Property::elastic_constant || c.property == Property::gravity_acceleration;
}

// The optimisation problem of one candidate, in the logarithms of the free scale variables: every
// condition is a power law in them, so each log-ratio is linear in x and the objective of each
// stage is a convex quadratic (with the quasi-static limit, a linear constraint) in x.
class Problem {
 public:
  /// `conditions`: similarity_conditions(scene, choice.values), shared by the candidates.
  Problem(const Scene& scene, const std::vector<Condition>& conditions, const SceneMaterial& candidate,
          const ScaleChoice& choice, const MatchOptions& o, std::optional<Fluid> lab_fluid)
      : scene_(scene), candidate_(candidate), lab_fluid_(std::move(lab_fluid)), base_(choice.values) {
    auto add = [&](const ScaleVariable& v, bool is_free) {
      if (!is_free) return;
      names_.push_back(v.name);
      bound_lo_.push_back(v.min.value_or(kOpenLower));
      bound_hi_.push_back(v.max.value_or(kOpenUpper));
      lo_.push_back(std::log(bound_lo_.back()));
      hi_.push_back(std::log(bound_hi_.back()));
      start_.push_back(std::log(v.value));
    };
    auto is_free = [](const ScaleVariable& v) {
      return v.status == VariableStatus::bounded || v.status == VariableStatus::free;
    };
    alpha_free_ = is_free(choice.alpha);
    n_free_ = is_free(choice.centrifuge_factor);
    lambda_free_ = is_free(choice.time_factor);
    add(choice.alpha, alpha_free_);
    add(choice.centrifuge_factor, n_free_);
    add(choice.time_factor, lambda_free_);
    if (scene.has(Effect::gravity)) {
      const EffectRule& g = rule_for(Effect::gravity);
      gravity_alpha_exponent_ = g.alpha_exponent;
      gravity_lambda_exponent_ = g.lambda_exponent;
    }
    if (scene.has(Effect::hertz) && scene.impact_speeds) {
      // docs/model.md §2.9: quasi-static Hertz needs g << c; never ask more than the original has.
      const double c0 = std::sqrt(scene.particles.youngs_modulus_pa / scene.particles.density_kg_m3);
      speed_limit_ = std::max(o.max_speed_over_sound_speed, scene.impact_speeds->max_m_s / c0);
      sound_speed_ = std::sqrt(candidate.youngs_modulus_pa / candidate.density_kg_m3);
    }
    // Which conditions there are, their original and candidate values and exponents do not depend
    // on the scale variables: an evaluation is arithmetic only.
    for (const Condition& c : conditions) {
      Term t;
      t.stage = is_stage_one(c) ? 1 : 2;
      t.environment = c.subject == "environment";
      t.original = c.original_value;
      t.alpha_power = index_of(alpha_exponents_, c.alpha_exponent);
      t.lambda_power = index_of(lambda_exponents_, c.lambda_exponent);
      if (!t.environment) {
        const std::optional<double> value = property_value(c.property, candidate_, lab_fluid_);
        t.known = value.has_value();
        t.candidate = value.value_or(0.0);
      }
      if (t.known) ++known_[t.stage - 1];
      terms_.push_back(t);
    }
    residuals_[0].resize(known_[0]);
    residuals_[1].resize(known_[1]);
    alpha_powers_.resize(alpha_exponents_.size());
    lambda_powers_.resize(lambda_exponents_.size());
  }

  std::size_t dimension() const { return names_.size(); }
  const std::vector<std::string>& names() const { return names_; }
  const std::vector<double>& lower() const { return lo_; }
  const std::vector<double>& upper() const { return hi_; }
  const std::vector<double>& default_start() const { return start_; }
  int evaluations = 0;

  ScaleVariables at(const double* x) const {
    ScaleVariables v = base_;
    std::size_t i = 0;
    // exp(ln(bound)) may differ from the bound by an ulp: clamp, so an optimum on a bound is on it.
    if (alpha_free_) v.alpha = std::clamp(std::exp(x[i]), bound_lo_[i], bound_hi_[i]), ++i;
    if (n_free_) v.centrifuge_factor = std::clamp(std::exp(x[i]), bound_lo_[i], bound_hi_[i]), ++i;
    if (lambda_free_) v.time_factor = std::clamp(std::exp(x[i]), bound_lo_[i], bound_hi_[i]), ++i;
    if (scene_.has(Effect::gravity)) {
      // Lab gravity n G equals the scaled acceleration G alpha^a lambda^l (the gravity rule).
      v.time_factor =
          std::pow(v.centrifuge_factor / std::pow(v.alpha, gravity_alpha_exponent_), 1.0 / gravity_lambda_exponent_);
    }
    return v;
  }

  std::vector<ConditionMismatch> mismatches(const ScaleVariables& v) const {
    std::vector<ConditionMismatch> out;
    for (const Condition& c : similarity_conditions(scene_, v)) {
      ConditionMismatch m;
      m.condition = c;
      m.stage = is_stage_one(c) ? 1 : 2;
      m.log_ratio = mismatch(c, candidate_, lab_fluid_);
      if (c.subject == "environment") {
        m.candidate_value = c.provided_value;
      } else {
        m.candidate_value = property_value(c.property, candidate_, lab_fluid_);
      }
      if (m.log_ratio) m.percent = 100.0 * std::expm1(*m.log_ratio);
      out.push_back(m);
    }
    return out;
  }

  /// Known log-ratios of one stage, in condition order: the values mismatches() gives, by the
  /// same arithmetic (similarity.cpp: required = original alpha^a lambda^l, then
  /// ln(candidate / required)), without building the conditions. The optimisers evaluate the
  /// objective and every constraint at the same point: the last point's residuals are kept.
  /// The reference stays valid until the next call.
  const std::vector<double>& residuals(const double* x, int stage) {
    ++evaluations;
    const std::size_t n = dimension();
    if (!cached_ || !std::equal(x, x + n, cached_x_.begin())) {
      cached_x_.assign(x, x + n);
      cached_ = true;
      const ScaleVariables v = at(x);
      // Conditions share exponents: each power once (the same doubles as one pow per condition).
      for (std::size_t i = 0; i < alpha_exponents_.size(); ++i)
        alpha_powers_[i] = std::pow(v.alpha, alpha_exponents_[i]);
      for (std::size_t i = 0; i < lambda_exponents_.size(); ++i)
        lambda_powers_[i] = std::pow(v.time_factor, lambda_exponents_[i]);
      std::size_t k[2] = {0, 0};
      for (const Term& t : terms_) {
        if (!t.known) continue;
        const double required = t.original * (alpha_powers_[t.alpha_power] * lambda_powers_[t.lambda_power]);
        const double provided = t.environment ? v.centrifuge_factor * t.original : t.candidate;
        residuals_[t.stage - 1][k[t.stage - 1]++] = std::log(provided / required);
      }
    }
    return residuals_[stage - 1];
  }

  double sum_of_squares(const double* x, int stage) {
    double s = 0.0;
    for (double r : residuals(x, stage)) s += r * r;
    return s;
  }

  bool has_speed_limit() const { return speed_limit_ > 0.0; }
  /// ln((g_max alpha / lambda) / c') - ln(limit) <= 0.
  double speed_limit_violation(const double* x) const {
    if (!has_speed_limit()) return -1.0;
    const ScaleVariables v = at(x);
    return std::log(scene_.impact_speeds->max_m_s * v.alpha / v.time_factor / sound_speed_ / speed_limit_);
  }
  double speed_limit() const { return speed_limit_; }

 private:
  // One condition of similarity_conditions(), reduced to what its log-ratio needs.
  struct Term {
    int stage = 1;
    bool environment = false;  // gravity: provided n G, required G alpha^a lambda^l
    bool known = true;         // the candidate (or its lab fluid) has the property
    double original = 0.0;     // the original value (G for the environment)
    double candidate = 0.0;
    std::size_t alpha_power = 0, lambda_power = 0;  // indices into the distinct exponents
  };
  static std::size_t index_of(std::vector<double>& exponents, double e) {
    const auto it = std::find(exponents.begin(), exponents.end(), e);
    if (it != exponents.end()) return static_cast<std::size_t>(it - exponents.begin());
    exponents.push_back(e);
    return exponents.size() - 1;
  }

  const Scene& scene_;
  const SceneMaterial& candidate_;
  std::optional<Fluid> lab_fluid_;
  ScaleVariables base_;
  bool alpha_free_ = false, n_free_ = false, lambda_free_ = false;
  double gravity_alpha_exponent_ = 0.0, gravity_lambda_exponent_ = 1.0;
  std::vector<std::string> names_;
  std::vector<double> lo_, hi_, start_, bound_lo_, bound_hi_;
  double speed_limit_ = 0.0, sound_speed_ = 0.0;
  std::vector<Term> terms_;
  std::size_t known_[2] = {0, 0};
  std::vector<double> residuals_[2];
  std::vector<double> alpha_exponents_, lambda_exponents_, alpha_powers_, lambda_powers_;
  std::vector<double> cached_x_;
  bool cached_ = false;
};

// Solves the small symmetric system (J^T J + eps I) dx = -J^T r by Gaussian elimination.
std::vector<double> least_squares_step(const std::vector<std::vector<double>>& jac, const std::vector<double>& r,
                                       std::size_t n) {
  std::vector<std::vector<double>> a(n, std::vector<double>(n + 1, 0.0));
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      for (std::size_t k = 0; k < r.size(); ++k) a[i][j] += jac[k][i] * jac[k][j];
    }
    // A tiny ridge picks the minimum-norm step (closest to the default choice) when the
    // conditions leave a direction free.
    a[i][i] += 1e-12;
    for (std::size_t k = 0; k < r.size(); ++k) a[i][n] -= jac[k][i] * r[k];
  }
  for (std::size_t c = 0; c < n; ++c) {
    std::size_t p = c;
    for (std::size_t i = c + 1; i < n; ++i) {
      if (std::abs(a[i][c]) > std::abs(a[p][c])) p = i;
    }
    std::swap(a[c], a[p]);
    for (std::size_t i = 0; i < n; ++i) {
      if (i == c) continue;
      const double f = a[i][c] / a[c][c];
      for (std::size_t j = c; j <= n; ++j) a[i][j] -= f * a[c][j];
    }
  }
  std::vector<double> dx(n);
  for (std::size_t i = 0; i < n; ++i) dx[i] = a[i][n] / a[i][i];
  return dx;
}

// The closed-form optimum of stage 1: the log-ratios are linear in x, so one Gauss-Newton step
// (Jacobian by finite differences inside the box, exact for a linear map) from the default choice is the
// unconstrained least-squares optimum; it is then clipped to the box.
std::vector<double> closed_form_start(Problem& p) {
  const std::size_t n = p.dimension();
  std::vector<double> x0 = p.default_start();
  for (std::size_t i = 0; i < n; ++i) x0[i] = std::clamp(x0[i], p.lower()[i], p.upper()[i]);
  const std::vector<double> r0 = p.residuals(x0.data(), 1);
  if (r0.empty()) return x0;
  std::vector<std::vector<double>> jac(r0.size(), std::vector<double>(n));
  for (std::size_t j = 0; j < n; ++j) {
    // Step inside the box (the variables are clamped to it): towards the side with more room.
    const double room_up = p.upper()[j] - x0[j], room_down = x0[j] - p.lower()[j];
    const double h = room_up >= room_down ? std::min(1.0, room_up) : -std::min(1.0, room_down);
    if (h == 0.0) continue;  // a degenerate box: the variable is fixed
    std::vector<double> x1 = x0;
    x1[j] += h;
    const std::vector<double> r1 = p.residuals(x1.data(), 1);
    for (std::size_t k = 0; k < r0.size(); ++k) jac[k][j] = (r1[k] - r0[k]) / h;
  }
  const std::vector<double> dx = least_squares_step(jac, r0, n);
  for (std::size_t i = 0; i < n; ++i) x0[i] = std::clamp(x0[i] + dx[i], p.lower()[i], p.upper()[i]);
  return x0;
}

struct StageData {
  Problem* problem;
  int stage;
};

double stage_objective(unsigned, const double* x, double*, void* data) {
  auto* d = static_cast<StageData*>(data);
  return d->problem->sum_of_squares(x, d->stage);
}

double speed_constraint(unsigned, const double* x, double*, void* data) {
  return static_cast<Problem*>(data)->speed_limit_violation(x);
}

struct HoldData {
  Problem* problem;
  std::size_t index;
  double target;
  double sign;
};

double hold_constraint(unsigned, const double* x, double*, void* data) {
  auto* d = static_cast<HoldData*>(data);
  const std::vector<double>& r = d->problem->residuals(x, 1);
  return d->sign * (r[d->index] - d->target) - kHoldTolerance;
}

const char* result_name(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval_reached";
    case nlopt::FTOL_REACHED: return "ftol_reached";
    case nlopt::XTOL_REACHED: return "xtol_reached";
    case nlopt::MAXEVAL_REACHED: return "maxeval_reached";
    case nlopt::MAXTIME_REACHED: return "maxtime_reached";
    case nlopt::FAILURE: return "failure";
    case nlopt::INVALID_ARGS: return "invalid_args";
    case nlopt::OUT_OF_MEMORY: return "out_of_memory";
    case nlopt::ROUNDOFF_LIMITED: return "roundoff_limited";
    case nlopt::FORCED_STOP: return "forced_stop";
    default: return "unknown";
  }
}

// nlopt::opt owns its nlopt_opt (created in the constructor, destroyed in the destructor): the
// C handle never escapes this file.
nlopt::opt make_optimizer(nlopt::algorithm algorithm, const Problem& p, int max_evaluations) {
  nlopt::opt opt(algorithm, static_cast<unsigned>(p.dimension()));
  opt.set_lower_bounds(p.lower());
  opt.set_upper_bounds(p.upper());
  opt.set_maxeval(max_evaluations);
  opt.set_xtol_abs(1e-12);
  opt.set_ftol_abs(1e-20);
  return opt;
}

std::string run(nlopt::opt& opt, std::vector<double>& x) {
  double f = 0.0;
  try {
    return result_name(opt.optimize(x, f));
  } catch (const nlopt::roundoff_limited&) {
    return "roundoff_limited";  // x holds the best point found
  } catch (const std::exception& e) {
    throw SolverError(std::string("NLopt ") + opt.get_algorithm_name() + " failed: " + e.what());
  }
}

// Chooses x for one candidate. Why these algorithms: each stage is a convex quadratic in log
// space, so a local method started at the closed-form optimum finds the global one; COBYLA is
// derivative-free (the objective goes through the condition table, not a formula we
// differentiate) and, unlike BOBYQA, handles the nonlinear inequality constraints (the
// quasi-static limit; in stage 2 the held stage-1 log-ratios). Where the closed-form start breaks
// the quasi-static limit there is no feasible closed form: ISRES (a global evolutionary method
// with inequality constraints; seeded, so runs are reproducible) looks for the feasible optimum
// first and COBYLA polishes it.
// Stage 1 (gravity and the elastic constant) does not involve the lab fluid: the fluid searches of
// one candidate share it. The same deterministic runs, so the same point, messages and count.
struct StageOne {
  bool done = false;
  std::vector<double> x;
  std::string start, termination;
  std::vector<std::string> algorithms;
  int evaluations = 0;
};

std::vector<double> optimise(Problem& p, const MatchOptions& o, OptimizerSummary& summary, StageOne& one) {
  std::vector<double> x;
  std::vector<std::string> algorithms;
  if (one.done) {
    x = one.x;
    summary.start = one.start;
    summary.termination = one.termination;
    algorithms = one.algorithms;
    p.evaluations += one.evaluations;
  } else {
    const int evaluations_before = p.evaluations;
    x = closed_form_start(p);
    summary.start = "closed-form least-squares optimum of the scale conditions, clipped to the bounds";
    if (p.has_speed_limit() && p.speed_limit_violation(x.data()) > 0.0) {
      nlopt::srand(20010701);
      nlopt::opt global = make_optimizer(nlopt::GN_ISRES, p, o.max_evaluations);
      StageData d{&p, 1};
      global.set_min_objective(stage_objective, &d);
      global.add_inequality_constraint(speed_constraint, &p, 0.0);
      summary.termination = run(global, x);
      algorithms.push_back("GN_ISRES");
      summary.start = "ISRES (the closed-form start breaks the quasi-static limit)";
    }
    {
      nlopt::opt local = make_optimizer(nlopt::LN_COBYLA, p, o.max_evaluations);
      StageData d{&p, 1};
      local.set_min_objective(stage_objective, &d);
      if (p.has_speed_limit()) local.add_inequality_constraint(speed_constraint, &p, 0.0);
      std::vector<double> step(p.dimension());
      for (std::size_t i = 0; i < step.size(); ++i)
        step[i] = std::clamp(0.1 * (p.upper()[i] - p.lower()[i]), 1e-3, 1.0);
      local.set_initial_step(step);
      summary.termination = run(local, x);
      algorithms.push_back("LN_COBYLA");
    }
    one = {true, x, summary.start, summary.termination, algorithms, p.evaluations - evaluations_before};
  }
  // Stage 2 only when there are stage-2 conditions the candidate knows.
  const std::vector<double> held = p.residuals(x.data(), 1);
  if (!p.residuals(x.data(), 2).empty()) {
    nlopt::opt local = make_optimizer(nlopt::LN_COBYLA, p, o.max_evaluations);
    StageData d{&p, 2};
    local.set_min_objective(stage_objective, &d);
    if (p.has_speed_limit()) local.add_inequality_constraint(speed_constraint, &p, 0.0);
    std::vector<HoldData> holds;
    holds.reserve(2 * held.size());
    for (std::size_t i = 0; i < held.size(); ++i) {
      holds.push_back({&p, i, held[i], 1.0});
      holds.push_back({&p, i, held[i], -1.0});
    }
    for (HoldData& h : holds) local.add_inequality_constraint(hold_constraint, &h, 0.0);
    std::vector<double> step(p.dimension());
    for (std::size_t i = 0; i < step.size(); ++i) step[i] = std::clamp(0.1 * (p.upper()[i] - p.lower()[i]), 1e-3, 1.0);
    local.set_initial_step(step);
    std::vector<double> x2 = x;
    const std::string t = run(local, x2);
    // Keep stage 2's point only if it really holds stage 1 and improves stage 2.
    bool holds_ok = true;
    const std::vector<double> r1 = p.residuals(x2.data(), 1);
    for (std::size_t i = 0; i < held.size(); ++i)
      holds_ok = holds_ok && std::abs(r1[i] - held[i]) <= 2 * kHoldTolerance;
    const bool feasible = !p.has_speed_limit() || p.speed_limit_violation(x2.data()) <= 1e-12;
    if (holds_ok && feasible && p.sum_of_squares(x2.data(), 2) <= p.sum_of_squares(x.data(), 2)) x = x2;
    summary.termination += "; stage 2: " + t;
    algorithms.push_back("LN_COBYLA (stage 2)");
  }
  for (const std::string& a : algorithms) summary.algorithm += (summary.algorithm.empty() ? "" : ", ") + a;
  return x;
}

double largest_length_m(const Scene& s) {
  double largest = s.particle_radius_m ? 2.0 * *s.particle_radius_m : 0.0;
  for (const NamedLength& l : s.lengths) largest = std::max(largest, l.value_m);
  return largest;
}

std::vector<double> speed_samples(const SpeedRange& r, int n) {
  if (r.max_m_s == r.min_m_s) return {r.min_m_s};
  std::vector<double> out;
  for (int i = 0; i < n; ++i) {
    const double f = static_cast<double>(i) / (n - 1);
    out.push_back(i == n - 1 ? r.max_m_s : r.min_m_s * std::pow(r.max_m_s / r.min_m_s, f));
  }
  return out;
}

ContactPair same_material_pair(const SceneMaterial& m, double radius_m, double damping_s) {
  ElasticMaterial e = m.elastic();
  e.damping_s = damping_s;
  const Body b = Body::sphere(e, radius_m);
  return make_contact(b, b, damping_s);
}

std::optional<RestitutionComparison> compare_restitution(const Scene& scene, const SceneMaterial& candidate,
                                                         const ScaleVariables& v,
                                                         const std::vector<ConditionMismatch>& mismatches,
                                                         const MatchOptions& o, CollisionEvaluator& evaluator,
                                                         std::vector<std::string>& warnings) {
  if (!scene.has(Effect::hertz) || !scene.particle_radius_m || !scene.impact_speeds) return std::nullopt;
  RestitutionComparison rc;
  double a_original = 0.0, a_scaled = 0.0;
  if (scene.has(Effect::viscoelastic)) {
    a_original = *scene.particles.damping_s;
    if (candidate.damping_s) {
      a_scaled = *candidate.damping_s;
      rc.damping_used = "candidate";
    } else {
      for (const ConditionMismatch& m : mismatches) {
        if (m.condition.property == Property::damping && m.condition.subject == "particles") {
          a_scaled = m.condition.required_value;
        }
      }
      rc.damping_used = "required";
    }
  } else {
    rc.damping_used = "elastic";
  }
  const double radius = *scene.particle_radius_m;
  const ContactPair original = same_material_pair(scene.particles, radius, a_original);
  const ContactPair scaled = same_material_pair(candidate, v.alpha * radius, a_scaled);
  const double length = largest_length_m(scene);
  if (scene.has(Effect::gravity)) {
    rc.time_unit =
        "sqrt(L / G), L = largest scene length (" + format_number(length) + " m); scaled: lambda sqrt(L / G)";
    rc.time_unit_s = std::sqrt(length / *scene.gravity_m_s2);
  } else {
    rc.time_unit = "L / g_max, L = largest scene length (" + format_number(length) + " m); scaled: lambda L / g_max";
    rc.time_unit_s = length / scene.impact_speeds->max_m_s;
  }
  rc.scaled_time_unit_s = v.time_factor * rc.time_unit_s;
  bool used_master = false, used_solver = false;
  double sum = 0.0;
  const double speed_factor = v.alpha / v.time_factor;
  for (double g : speed_samples(*scene.impact_speeds, o.speed_samples)) {
    RestitutionSample s;
    s.impact_speed_m_s = g;
    s.scaled_impact_speed_m_s = g * speed_factor;
    const CollisionScales so = collision_scales(original, g);
    const CollisionScales ss = collision_scales(scaled, s.scaled_impact_speed_m_s);
    s.original_beta = so.beta;
    s.scaled_beta = ss.beta;
    const CollisionEstimate eo = evaluator.evaluate(so.beta, o.criterion);
    const CollisionEstimate es = evaluator.evaluate(ss.beta, o.criterion);
    bool ok = true;
    for (const CollisionEstimate* e : {&eo, &es}) {
      (e->source == RestitutionModel::Source::solver ? used_solver : used_master) = true;
      if (!e->ended) {
        warnings.push_back("collision at beta = " + brief(e == &eo ? so.beta : ss.beta) +
                           " did not end: " + e->message);
        ok = false;
      }
    }
    if (!ok) continue;
    s.original_restitution = eo.values.restitution;
    s.scaled_restitution = es.values.restitution;
    s.original_duration_s = eo.values.duration * so.tau0_s;
    s.scaled_duration_s = es.values.duration * ss.tau0_s;
    // Validity and the camera use the physical duration: the bodies separate when the force
    // vanishes, long before the overlap end's creep is over (docs/collision.md, "End of the collision").
    s.scaled_physical_duration_s = s.scaled_duration_s;
    if (o.criterion != EndCriterion::force) {
      const CollisionEstimate ef = evaluator.evaluate(ss.beta, EndCriterion::force);
      if (ef.ended) s.scaled_physical_duration_s = ef.values.duration * ss.tau0_s;
    }
    const double d = std::abs(s.scaled_restitution - s.original_restitution);
    rc.max_abs_diff = std::max(rc.max_abs_diff, d);
    sum += d;
    rc.original_duration_over_time_unit =
        std::max(rc.original_duration_over_time_unit, s.original_duration_s / rc.time_unit_s);
    rc.scaled_duration_over_time_unit =
        std::max(rc.scaled_duration_over_time_unit, s.scaled_duration_s / rc.scaled_time_unit_s);
    if (a_scaled > kViscoelasticMaxDampingOverDuration * s.scaled_physical_duration_s) {
      warnings.push_back("scaled collision at " + brief(s.scaled_impact_speed_m_s) + " m/s: A' = " + brief(a_scaled) +
                         " s > " + format_number(kViscoelasticMaxDampingOverDuration) + " x collision time " +
                         brief(s.scaled_physical_duration_s) + " s (force end)" + ", outside the viscoelastic model" +
                         (rc.damping_used == "required" ? " (A' assumed = the required value)" : ""));
    }
    rc.samples.push_back(s);
  }
  if (!rc.samples.empty()) rc.mean_abs_diff = sum / static_cast<double>(rc.samples.size());
  rc.restitution_source = used_master && used_solver ? "master_curve+solver" : used_solver ? "solver" : "master_curve";
  const double c_scaled = std::sqrt(candidate.youngs_modulus_pa / candidate.density_kg_m3);
  const double g_scaled = scene.impact_speeds->max_m_s * speed_factor;
  if (g_scaled / c_scaled > kQuasiStaticMaxSpeedOverSoundSpeed) {
    warnings.push_back("scaled impact speed " + brief(g_scaled) + " m/s / sound speed " + brief(c_scaled) +
                       " m/s = " + brief(g_scaled / c_scaled) + " > " +
                       format_number(kQuasiStaticMaxSpeedOverSoundSpeed) + ": outside the quasi-static Hertz model");
  }
  return rc;
}

// The cost of an unknown property (docs/ranking.md): the squared spread of ln(value) among the
// database materials of the candidate's category that know it, else among all materials, else
// kDefaultUnknownLogSd.
class UnknownCosts {
 public:
  UnknownCosts() = default;
  explicit UnknownCosts(const std::vector<Material>& rows) {
    for (Property p : {Property::damping, Property::friction, Property::surface_energy_over_density}) {
      std::map<std::string, std::vector<double>> by_category;
      std::vector<double> all;
      for (const Material& m : rows) {
        if (const std::optional<double> v = row_value(p, m); v && *v > 0.0) {
          by_category[m.category].push_back(std::log(*v));
          all.push_back(std::log(*v));
        }
      }
      for (const auto& [category, logs] : by_category) {
        if (logs.size() >= 2) {
          spreads_[{to_string(p), category}] = {to_string(p), category, static_cast<int>(logs.size()), sd(logs),
                                                mean(logs)};
        }
      }
      if (all.size() >= 2)
        spreads_[{to_string(p), ""}] = {to_string(p), "", static_cast<int>(all.size()), sd(all), mean(all)};
    }
  }

  /// The spread used for `property` of a material of `category`, and remembers that it was used.
  const UnknownSpread& spread(Property property, const std::string& category) {
    const std::string name = to_string(property);
    for (const std::string& c : {category, std::string()}) {
      if (auto it = spreads_.find({name, c}); it != spreads_.end()) return used(it->second);
    }
    auto [it, inserted] = spreads_.emplace(std::make_pair(name, std::string("(default)")),
                                           UnknownSpread{name, "(default)", 0, kDefaultUnknownLogSd, std::nullopt});
    return used(it->second);
  }

  std::vector<UnknownSpread> used_spreads() const {
    std::vector<UnknownSpread> out;
    for (const auto& key : used_) out.push_back(spreads_.at(key));
    return out;
  }

 private:
  static std::optional<double> row_value(Property p, const Material& m) {
    switch (p) {
      case Property::damping: return m.damping_s;
      case Property::friction: return m.friction;
      case Property::surface_energy_over_density:
        if (m.surface_energy_j_m2) return *m.surface_energy_j_m2 / m.density_kg_m3;
        return std::nullopt;
      default: return std::nullopt;
    }
  }
  static double mean(const std::vector<double>& x) {
    double m = 0.0;
    for (double v : x) m += v;
    return m / static_cast<double>(x.size());
  }
  static double sd(const std::vector<double>& x) {
    const double m = mean(x);
    double ss = 0.0;
    for (double v : x) ss += (v - m) * (v - m);
    return std::sqrt(ss / static_cast<double>(x.size() - 1));
  }
  const UnknownSpread& used(const UnknownSpread& s) {
    const std::pair<std::string, std::string> key{s.property, s.category};
    if (std::find(used_.begin(), used_.end(), key) == used_.end()) used_.push_back(key);
    return s;
  }
  std::map<std::pair<std::string, std::string>, UnknownSpread> spreads_;
  std::vector<std::pair<std::string, std::string>> used_;
};

void check_plausibility(const Scene& scene, CandidateMatch& m);

// The expected squared log-ratio if the unknown value were a typical member of the spread's
// materials: (mean of ln - ln required)^2 + sd^2; without a mean (the default), sd^2.
double unknown_cost(const UnknownSpread& s, double required) {
  const double offset = s.log_mean && required > 0.0 ? *s.log_mean - std::log(required) : 0.0;
  return offset * offset + s.log_sd * s.log_sd;
}

CandidateMatch match_one_fluid(const Scene& scene, const std::vector<Condition>& conditions,
                               const SceneMaterial& candidate, const ScaleChoice& choice, const MatchOptions& o,
                               UnknownCosts& costs, const std::optional<Fluid>& lab_fluid, StageOne& stage_one) {
  CandidateMatch m;
  m.material = candidate;
  m.category = candidate.category;
  Problem p(scene, conditions, candidate, choice, o, lab_fluid);
  m.optimizer.variables = p.names();
  std::vector<double> x;
  if (p.dimension() == 0) {
    m.optimizer.algorithm = "none (no free scale variable)";
    m.optimizer.start = "the scene's scale variables";
    m.optimizer.termination = "not run";
  } else {
    x = optimise(p, o, m.optimizer, stage_one);
  }
  m.optimizer.evaluations = p.evaluations;
  m.scale = p.at(x.data());
  if (p.has_speed_limit() && p.speed_limit_violation(x.data()) > 1e-12) {
    m.optimizer.constraint_satisfied = false;
    m.warnings.push_back("no scale variables in the bounds keep g'/c' <= " + brief(p.speed_limit()));
  }
  m.mismatches = p.mismatches(m.scale);
  for (const ConditionMismatch& c : m.mismatches) {
    if (c.log_ratio) {
      m.known_objective += *c.log_ratio * *c.log_ratio;
      ++m.known_conditions;
    } else {
      m.unknown_conditions.push_back(c.condition.subject + " " + to_string(c.condition.property));
      m.assumed_cost +=
          unknown_cost(costs.spread(c.condition.property, candidate.category), c.condition.required_value);
    }
    if (c.condition.property == Property::damping) {
      m.damping_checked = m.damping_checked.value_or(true) && c.log_ratio.has_value();
    }
  }
  if (m.known_objective < kObjectiveNoise) m.known_objective = 0.0;
  m.objective = m.known_objective + m.assumed_cost;
  // The restitution comparison does not enter the ranking: add_restitution, once ranked.
  check_plausibility(scene, m);
  return m;
}

// The restitution comparison of a matched candidate (its warnings after the optimiser's).
void add_restitution(const Scene& scene, CandidateMatch& m, const MatchOptions& o, CollisionEvaluator& evaluator) {
  m.restitution = compare_restitution(scene, m.material, m.scale, m.mismatches, o, evaluator, m.warnings);
}

// What makes a candidate implausible whatever its objective (docs/ranking.md): lab collisions past
// first yield (the viscoelastic model does not hold), a lab particle radius outside the lab's
// bounds. The reasons demote it below every plausible candidate.
void check_plausibility(const Scene& scene, CandidateMatch& m) {
  if (scene.impact_speeds)
    m.lab_max_impact_speed_m_s = scene.impact_speeds->max_m_s * m.scale.alpha / m.scale.time_factor;
  if (!scene.particle_radius_m) return;
  const double lab_radius = m.scale.alpha * *scene.particle_radius_m;
  const LabLimits& lab = scene.lab;
  if ((lab.min_particle_radius_m && lab_radius < *lab.min_particle_radius_m * (1 - 1e-12)) ||
      (lab.max_particle_radius_m && lab_radius > *lab.max_particle_radius_m * (1 + 1e-12))) {
    m.demotion_reasons.push_back(
        "lab particle radius " + brief(lab_radius) + " m is outside the lab bounds /lab (" +
        (lab.min_particle_radius_m ? brief(*lab.min_particle_radius_m) : std::string("-")) + " to " +
        (lab.max_particle_radius_m ? brief(*lab.max_particle_radius_m) : std::string("-")) + " m)");
  }
  if (!scene.has(Effect::hertz) || !m.lab_max_impact_speed_m_s) return;
  m.lab_yield_speed_m_s = first_yield_speed_m_s(m.material, lab_radius);
  if (!m.lab_yield_speed_m_s) return;
  // Plastic lab collisions are a mismatch only where the original's are less plastic: the ratio
  // of the highest impact speed to the first-yield speed must not exceed the original's (nor 1
  // when the original's is unknown or below 1).
  const double lab_ratio = *m.lab_max_impact_speed_m_s / *m.lab_yield_speed_m_s;
  const std::optional<double> original_yield = first_yield_speed_m_s(scene.particles, *scene.particle_radius_m);
  const double allowed = original_yield ? std::max(1.0, scene.impact_speeds->max_m_s / *original_yield) : 1.0;
  if (lab_ratio > allowed) {
    m.demotion_reasons.push_back("plastic above " + brief(*m.lab_yield_speed_m_s) + " m/s (lab impact speeds up to " +
                                 brief(*m.lab_max_impact_speed_m_s) + " m/s; yield strength " +
                                 brief(*m.material.yield_strength_pa) + " Pa, first yield p0 = 1.60 Y" +
                                 (allowed > 1.0 ? "; more plastic than the original, whose speeds reach " +
                                                      brief(allowed) + " x its first-yield speed"
                                                : std::string()) +
                                 ")");
  }
}

// The sum of the squared known log-ratios of `conditions` (at any scale choice) for a candidate
// and lab fluid at v, in condition order: what summing over the mismatches at v gives, bit for
// bit (the same arithmetic as similarity_conditions and mismatch in similarity.cpp).
double known_objective(const std::vector<Condition>& conditions, const SceneMaterial& candidate,
                       const std::optional<Fluid>& lab_fluid, const ScaleVariables& v) {
  double s = 0.0;
  for (const Condition& c : conditions) {
    const bool environment = c.subject == "environment";
    const std::optional<double> value = environment ? std::optional<double>(v.centrifuge_factor * c.original_value)
                                                    : property_value(c.property, candidate, lab_fluid);
    if (!value) continue;
    const double required =
        c.original_value * (std::pow(v.alpha, c.alpha_exponent) * std::pow(v.time_factor, c.lambda_exponent));
    const double r = std::log(*value / required);
    s += r * r;
  }
  return s;
}

bool has_fluid_effect(const Scene& scene) { return scene.has(Effect::stokes_drag) || scene.has(Effect::buoyancy); }

// With a fluid effect and lab fluids to choose from, the fluid is a search variable too: the
// candidate is matched with each fluid that has the properties the effects need, and the best
// (smallest objective; the first of equal ones) is kept.
CandidateMatch match_one(const Scene& scene, const SceneMaterial& candidate, const ScaleChoice& choice,
                         const MatchOptions& o, UnknownCosts& costs) {
  // The conditions' structure and original values are the same at every scale choice.
  const std::vector<Condition> conditions = similarity_conditions(scene, choice.values);
  StageOne stage_one;
  if (!has_fluid_effect(scene) || o.lab_fluids.empty()) {
    return match_one_fluid(scene, conditions, candidate, choice, o, costs, scene.fluid, stage_one);
  }
  // Screening: every viable fluid's known objective at the scale variables optimised with the
  // scene's own fluid (cheap: no optimisation, no collision), then the full search with the
  // kFluidShortlist best of them (docs/ranking.md).
  constexpr std::size_t kFluidShortlist = 3;
  const CandidateMatch base = match_one_fluid(scene, conditions, candidate, choice, o, costs, scene.fluid, stage_one);
  std::vector<std::pair<double, const FluidRecord*>> screened;
  for (const FluidRecord& f : o.lab_fluids) {
    if (scene.has(Effect::stokes_drag) && !f.dynamic_viscosity_pa_s) continue;
    if (scene.has(Effect::buoyancy) && !f.density_kg_m3) continue;
    screened.emplace_back(known_objective(conditions, candidate, Fluid{f.dynamic_viscosity_pa_s, f.density_kg_m3},
                                          base.scale),
                          &f);
  }
  if (screened.empty()) return base;
  std::stable_sort(screened.begin(), screened.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::optional<CandidateMatch> best;
  for (std::size_t i = 0; i < screened.size() && i < kFluidShortlist; ++i) {
    const FluidRecord& f = *screened[i].second;
    CandidateMatch m = match_one_fluid(scene, conditions, candidate, choice, o, costs,
                                       Fluid{f.dynamic_viscosity_pa_s, f.density_kg_m3}, stage_one);
    if (!best || m.objective < best->objective) {
      m.lab_fluid = f;
      best = std::move(m);
    }
  }
  return std::move(*best);
}

// What rank_candidates and mark_near_ties read (and the material, to match the candidate again).
CandidateMatch ranking_part(CandidateMatch&& m) {
  CandidateMatch r;
  r.material = std::move(m.material);
  r.category = std::move(m.category);
  r.is_original = m.is_original;
  r.scale = m.scale;
  r.objective = m.objective;
  r.known_objective = m.known_objective;
  r.assumed_cost = m.assumed_cost;
  r.known_conditions = m.known_conditions;
  r.unknown_conditions = std::move(m.unknown_conditions);
  r.demotion_reasons = std::move(m.demotion_reasons);
  r.damping_checked = m.damping_checked;
  return r;
}

// The practical order of tied candidates (docs/ranking.md): the original material first (no
// substitute needed), then fewer unknown conditions, then the smaller centrifuge factor, then the
// larger alpha (the largest lab model), then the name.
bool practical_order(const CandidateMatch& a, const CandidateMatch& b) {
  if (a.is_original != b.is_original) return a.is_original;
  if (a.unknown_conditions.size() != b.unknown_conditions.size()) {
    return a.unknown_conditions.size() < b.unknown_conditions.size();
  }
  if (a.scale.centrifuge_factor != b.scale.centrifuge_factor)
    return a.scale.centrifuge_factor < b.scale.centrifuge_factor;
  if (a.scale.alpha != b.scale.alpha) return a.scale.alpha > b.scale.alpha;
  return a.material.name < b.material.name;
}

bool ties(double a, double b) { return std::abs(a - b) <= std::max(kObjectiveNoise, 1e-9 * std::max(a, b)); }

}  // namespace

// Plausible candidates first; within each part by objective, ties in the practical order.
// Sorted through an index (the same stable order), then each candidate moved once: a large
// database's candidates are not moved O(N log N) times.
void rank_candidates(std::vector<CandidateMatch>& c) {
  std::vector<std::size_t> order(c.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t ia, std::size_t ib) {
    const CandidateMatch& a = c[ia];
    const CandidateMatch& b = c[ib];
    if (a.demotion_reasons.empty() != b.demotion_reasons.empty()) return a.demotion_reasons.empty();
    return a.objective < b.objective;
  });
  for (std::size_t i = 0; i < order.size();) {
    const CandidateMatch& first = c[order[i]];
    std::size_t j = i + 1;
    while (j < order.size() && c[order[j]].demotion_reasons.empty() == first.demotion_reasons.empty() &&
           ties(c[order[j]].objective, first.objective)) {
      ++j;
    }
    std::stable_sort(order.begin() + static_cast<long>(i), order.begin() + static_cast<long>(j),
                     [&](std::size_t a, std::size_t b) { return practical_order(c[a], c[b]); });
    i = j;
  }
  // Position k receives candidate order[k]: follow each cycle of the permutation.
  std::vector<bool> placed(c.size(), false);
  for (std::size_t start = 0; start < c.size(); ++start) {
    if (placed[start]) continue;
    CandidateMatch held = std::move(c[start]);
    std::size_t k = start;
    while (order[k] != start) {
      c[k] = std::move(c[order[k]]);
      placed[k] = true;
      k = order[k];
    }
    c[k] = std::move(held);
    placed[k] = true;
  }
  for (std::size_t i = 0; i < c.size(); ++i) c[i].rank = static_cast<int>(i + 1);
}

namespace {

// Near ties among the ranked candidates, on the known part of the objective (the assumed cost of
// unknowns is the same for every candidate of a category and would make everything a near tie):
// with those sorted, the candidates within near_tie_relative of one candidate are a contiguous
// window, found in O(N log N) overall; at most kNearTieNames names are kept per candidate
// (near_tie_count has them all).
constexpr std::size_t kNearTieNames = 20;
void mark_near_ties(std::vector<CandidateMatch>& c, double relative) {
  std::vector<std::size_t> order(c.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto value = [&](std::size_t i) { return c[i].known_objective; };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return value(a) < value(b); });
  auto near = [&](double a, double b) {
    return std::abs(a - b) <= relative * std::max(a, b) || std::abs(a - b) <= 1e-15;
  };
  std::size_t lo = 0, hi = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const double o = value(order[k]);
    while (!near(value(order[lo]), o)) ++lo;
    if (hi < k) hi = k;
    while (hi + 1 < order.size() && near(value(order[hi + 1]), o)) ++hi;
    CandidateMatch& m = c[order[k]];
    m.near_tie_count = hi - lo;
    if (order[k] >= kDetailedCandidates && !m.is_original) continue;
    std::vector<std::size_t> window;
    for (std::size_t w = lo; w <= hi; ++w) {
      if (w != k) window.push_back(order[w]);
    }
    std::sort(window.begin(), window.end());  // by rank
    for (std::size_t w = 0; w < window.size() && w < kNearTieNames; ++w)
      m.near_tie_with.push_back(c[window[w]].material.name);
  }
}

// Deterministic standard normal deviates (Box-Muller on a 64-bit Mersenne Twister, whose output
// is fixed by the standard): the same seed gives the same samples with every compiler.
class Normal {
 public:
  explicit Normal(unsigned long long seed) : rng_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = (static_cast<double>(rng_() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = static_cast<double>(rng_() >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * M_PI * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 rng_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// Provenance of the Y, nu, rho source (the part before the first "; A:" etc.): the weakest tag
// present decides (docs/ranking.md).
double youngs_relative_uncertainty(const SceneMaterial& m) {
  if (m.category == "elastomer") return 0.30;  // E from Shore hardness (Gent's relation)
  if (m.category == "other") return 0.50;      // order-of-magnitude rows (hydrogel)
  if (m.category == "mineral") return 0.20;    // natural rocks vary widely (materials_db/README.md)
  const std::string base = m.source.substr(0, m.source.find("; A:"));
  if (base.find("[H]") != std::string::npos) return 0.10;
  if (base.find("[V]") != std::string::npos || base.find("[D]") != std::string::npos) return 0.05;
  return 0.10;  // no provenance tag
}

}  // namespace

std::optional<double> first_yield_speed_m_s(const SceneMaterial& material, double radius_m) {
  if (!material.yield_strength_pa) return std::nullopt;
  const Body b = Body::sphere(material.elastic(), radius_m);
  const ContactPair pair = make_contact(b, b, 0.0);
  return yield_onset_speed_m_s(pair.effective_modulus_pa, pair.effective_radius_m, pair.effective_mass_kg,
                               *material.yield_strength_pa);
}

double relative_uncertainty(Property property, const SceneMaterial& m, const std::optional<FluidRecord>& fluid_record) {
  constexpr double rho = 0.02;  // density, relative
  switch (property) {
    case Property::gravity_acceleration: return 0.0;
    case Property::elastic_constant: {
      // K = Y / (rho (1 - nu^2)): d ln K / d nu = 2 nu / (1 - nu^2), with sigma(nu) = 0.02.
      const double y = youngs_relative_uncertainty(m);
      const double nu = 2.0 * m.poisson_ratio / (1.0 - m.poisson_ratio * m.poisson_ratio) * 0.02;
      return std::sqrt(y * y + rho * rho + nu * nu);
    }
    case Property::damping:
      if (m.damping_s && m.damping_uncertainty_s && *m.damping_s > 0.0) return *m.damping_uncertainty_s / *m.damping_s;
      return 0.20;
    case Property::friction:
    case Property::rolling_friction: return 0.30;
    case Property::surface_energy_over_density: {
      const double g = m.surface_energy_j_m2 && m.surface_energy_uncertainty_j_m2 && *m.surface_energy_j_m2 > 0.0
                           ? *m.surface_energy_uncertainty_j_m2 / *m.surface_energy_j_m2
                           : 0.30;
      return std::sqrt(g * g + rho * rho);
    }
    case Property::fluid_viscosity_over_density: {
      double v = 0.02;
      if (fluid_record && fluid_record->dynamic_viscosity_pa_s && fluid_record->viscosity_uncertainty_pa_s) {
        v = *fluid_record->viscosity_uncertainty_pa_s / *fluid_record->dynamic_viscosity_pa_s;
      }
      return std::sqrt(v * v + rho * rho);
    }
    case Property::fluid_density_ratio: {
      double d = 0.005;
      if (fluid_record && fluid_record->density_kg_m3 && fluid_record->density_uncertainty_kg_m3) {
        d = *fluid_record->density_uncertainty_kg_m3 / *fluid_record->density_kg_m3;
      }
      return std::sqrt(d * d + rho * rho);
    }
  }
  return 0.0;
}

namespace {

// Monte Carlo over the data uncertainty (docs/ranking.md): every known log-ratio m of a candidate
// becomes m + s_c z_c - s_o z_o (its own property drawn, and the original's, which sets the
// required value: one draw per sample shared by all candidates); an unknown one keeps its assumed
// cost s^2; the scale variables stay at the candidate's optimum. `c` is ranked.
void propagate_uncertainty(const Scene& scene, std::vector<CandidateMatch>& c, const MatchOptions& o,
                           UnknownCosts& costs) {
  if (o.uncertainty_samples == 0 || c.empty()) return;
  // The kDetailedCandidates best (and the original material wherever it is ranked): in order.
  std::vector<CandidateMatch*> sampled;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (i < kDetailedCandidates || c[i].is_original) sampled.push_back(&c[i]);
  }
  auto cs = [&](std::size_t i) -> CandidateMatch& { return *sampled[i]; };
  const std::size_t n = sampled.size(), k = c.front().mismatches.size();
  const double met = std::log1p(o.tolerance);
  // Per candidate and condition: the log-ratio, its own sigma, the original's sigma; unknown: sd.
  struct Term {
    double m = 0.0, own = 0.0, original = 0.0;
    bool known = true, environment = false;
  };
  std::vector<Term> terms(n * k);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < k && j < cs(i).mismatches.size(); ++j) {
      const ConditionMismatch& cm = cs(i).mismatches[j];
      Term& t = terms[i * k + j];
      t.environment = cm.condition.subject == "environment";
      if (t.environment) {
        t.m = cm.log_ratio.value_or(0.0);
        continue;
      }
      const SceneMaterial& original = cm.condition.subject == "wall" && scene.wall ? *scene.wall : scene.particles;
      t.original = relative_uncertainty(cm.condition.property, original);
      if (cm.log_ratio) {
        t.m = *cm.log_ratio;
        t.own = cs(i).is_original ? 0.0 : relative_uncertainty(cm.condition.property, cs(i).material, cs(i).lab_fluid);
        if (cs(i).is_original) t.original = 0.0;  // the same material: its draw cancels
      } else {
        t.known = false;
        t.m = unknown_cost(costs.spread(cm.condition.property, cs(i).category), cm.condition.required_value);
      }
    }
  }
  Normal normal(o.uncertainty_seed);
  std::vector<double> sum(n, 0.0), sum2(n, 0.0), z_original(k), objective(n);
  std::vector<long> best_count(n, 0), beats_first(n, 0), met_count(n * k, 0);
  for (int s = 0; s < o.uncertainty_samples; ++s) {
    for (std::size_t j = 0; j < k; ++j) z_original[j] = normal();
    std::size_t best = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double f = 0.0;
      for (std::size_t j = 0; j < k; ++j) {
        const Term& t = terms[i * k + j];
        if (t.environment) {
          f += t.m * t.m;
          continue;
        }
        if (!t.known) {  // the assumed cost is a rule, not a measurement: it is not drawn
          f += t.m;
          continue;
        }
        const double x = t.m + t.own * normal() - t.original * z_original[j];
        f += x * x;
        if (std::abs(x) <= met) ++met_count[i * k + j];
      }
      objective[i] = f;
      sum[i] += f;
      sum2[i] += f * f;
      if (f < objective[best]) best = i;
    }
    ++best_count[best];
    for (std::size_t i = 1; i < n; ++i) beats_first[i] += objective[i] < objective[0];
  }
  const double samples = o.uncertainty_samples;
  for (std::size_t i = 0; i < n; ++i) {
    CandidateUncertainty u;
    u.objective_mean = sum[i] / samples;
    u.objective_sd = std::sqrt(std::max(0.0, sum2[i] / samples - u.objective_mean * u.objective_mean));
    u.probability_best = best_count[i] / samples;
    u.probability_beats_recommended = i == 0 ? 0.0 : beats_first[i] / samples;
    u.indistinguishable_from_best = i == 0 || u.probability_beats_recommended >= kIndistinguishableProbability;
    for (std::size_t j = 0; j < k && j < cs(i).mismatches.size(); ++j) {
      const ConditionMismatch& cm = cs(i).mismatches[j];
      if (cm.condition.subject == "environment") continue;
      ConditionProbability p;
      p.condition = cm.condition.subject + " " + to_string(cm.condition.property);
      if (terms[i * k + j].known) p.probability = met_count[i * k + j] / samples;
      u.conditions.push_back(p);
    }
    cs(i).uncertainty = u;
  }
}

}  // namespace

void MatchOptions::validate() const {
  restitution.validate();
  if (category) {
    const std::vector<std::string>& all = material_categories();
    if (std::find(all.begin(), all.end(), *category) == all.end()) {
      std::string list;
      for (const std::string& a : all) list += (list.empty() ? "" : ", ") + a;
      throw InputError("category = \"" + *category + "\" is not a material category; allowed: " + list);
    }
  }
  if (speed_samples < 2 || speed_samples > 1000) {
    throw InputError("speed_samples = " + std::to_string(speed_samples) + " is out of range: must lie in [2, 1000]");
  }
  if (!(near_tie_relative >= 0.0 && near_tie_relative <= 1.0)) {
    throw InputError("near_tie_relative = " + format_number(near_tie_relative) +
                     " is out of range: must lie in [0, 1]");
  }
  if (!(max_speed_over_sound_speed > 0.0 && max_speed_over_sound_speed <= 1.0)) {
    throw InputError("max_speed_over_sound_speed = " + format_number(max_speed_over_sound_speed) +
                     " is out of range: must lie in (0, 1]");
  }
  if (max_evaluations < 10 || max_evaluations > 1000000) {
    throw InputError("max_evaluations = " + std::to_string(max_evaluations) +
                     " is out of range: must lie in [10, 1e6]");
  }
  if (uncertainty_samples < 0 || uncertainty_samples > 1000000) {
    throw InputError("uncertainty_samples = " + std::to_string(uncertainty_samples) +
                     " is out of range: must lie in [0, 1e6]");
  }
  if (!(tolerance > 0.0 && tolerance < 1.0)) {
    throw InputError("tolerance = " + format_number(tolerance) + " is out of range: must lie in (0, 1)");
  }
  for (std::size_t i = 0; i < lab_fluids.size(); ++i) lab_fluids[i].validate("lab_fluids[" + std::to_string(i) + "]: ");
}

CandidateMatch match_candidate(const Scene& scene, const SceneMaterial& candidate, const MatchOptions& options) {
  options.validate();
  scene.validate();
  CollisionEvaluator evaluator(options.restitution);
  UnknownCosts costs;
  CandidateMatch m = match_one(scene, candidate, choose_scale_variables(scene), options, costs);
  add_restitution(scene, m, options, evaluator);
  return m;
}

MatchResult match_materials(const Scene& scene, const MaterialDatabase& db, const MatchOptions& options) {
  options.validate();
  scene.validate();
  return detail::match_materials_in(scene, db.all(), db, options);
}

MatchResult detail::match_materials_in(const Scene& scene, std::vector<Material> rows, const MaterialDatabase& db,
                                       const MatchOptions& options) {
  options.validate();
  scene.validate();
  MatchResult r;
  r.scale = choose_scale_variables(scene);
  r.free_variables = r.scale.free_variables();
  r.criterion = options.criterion;
  r.tolerance = options.tolerance;
  r.uncertainty_samples = options.uncertainty_samples;
  r.uncertainty_seed = options.uncertainty_seed;
  r.objective =
      "sum of squared log-ratios ln(candidate / required) over the conditions, all weights 1; an unknown "
      "condition costs the expected squared log-ratio of a typical material of the candidate's category "
      "((mean - ln required)^2 + sd^2 of ln(value) there); scale variables "
      "chosen lexicographically: first gravity and the elastic constant, then (holding those) the other "
      "conditions";
  r.ranking_rule =
      "plausible candidates first (demoted: plastic lab collisions, ...), each part by objective; objectives "
      "within 1e-12 (or 1e-9 relative) are ties, ordered: the original material, fewer unknown conditions, "
      "smaller centrifuge factor, larger alpha, name";

  std::vector<std::string> categories, names;
  if (options.category) {
    categories = {*options.category};
  } else if (scene.candidates) {
    categories = scene.candidates->categories;
    names = scene.candidates->names;
  }
  const bool filtered = !categories.empty() || !names.empty();
  auto passes = [&](const std::string& name, const std::string& category) {
    if (!filtered) return true;
    if (std::find(categories.begin(), categories.end(), category) != categories.end()) return true;
    for (const std::string& n : names) {
      if (lower(n) == lower(name)) return true;
    }
    return false;
  };

  const std::string original_name = lower(scene.particles.name);
  std::vector<std::pair<SceneMaterial, std::string>> pool;
  std::optional<std::string> original_category;
  UnknownCosts costs(rows);
  pool.reserve(rows.size());
  for (Material& row : rows) {
    if (lower(row.name) == original_name) original_category = row.category;
    if (!row.poisson_ratio) {
      ++r.skipped_without_poisson_ratio;
    } else if (lower(row.name) != original_name && passes(row.name, row.category)) {
      // (the scene's own version of the original, with its inline values, is added below)
      pool.emplace_back(scene_material_from(row), row.category);
    }
    // A large user database: each row released once it is a candidate (moved out and destroyed;
    // assigning an empty row would keep the strings' capacity).
    { const Material released = std::move(row); }
  }
  std::vector<Material>().swap(rows);
  const bool original_passes = passes(scene.particles.name, original_category.value_or(""));
  if (pool.empty() && !original_passes) {
    const std::string field = options.category ? "category" : "/candidates";
    throw InputError(field + ": the filter leaves no database material with a Poisson ratio", field);
  }

  MatchOptions o = options;
  if (o.lab_fluids.empty() && has_fluid_effect(scene)) o.lab_fluids = db.fluids();
  CollisionEvaluator evaluator(o.restitution);
  {
    SceneMaterial original = scene.particles;
    if (original.category.empty()) original.category = original_category.value_or("");
    CandidateMatch m = match_one(scene, original, r.scale, o, costs);
    m.is_original = true;
    if (original_passes) r.candidates.push_back(m);
    r.original = std::move(m);
  }
  // A database with more candidates than kDetailedCandidates (a large user database): each
  // candidate is kept with what the ranking needs only, and the kDetailedCandidates best are
  // matched again in full once ranked (the match is deterministic: the same result), so memory
  // does not grow with the per-condition detail of every row.
  const bool compact = r.candidates.size() + pool.size() > kDetailedCandidates;
  r.candidates.reserve(r.candidates.size() + pool.size());
  for (auto& [material, category] : pool) {
    material.category = category;
    CandidateMatch m = match_one(scene, material, r.scale, o, costs);
    { const SceneMaterial released = std::move(material); }  // copied into the candidate
    r.candidates.push_back(compact ? ranking_part(std::move(m)) : std::move(m));
  }
  rank_candidates(r.candidates);
  if (compact) {
    for (std::size_t i = 0; i < r.candidates.size() && i < kDetailedCandidates; ++i) {
      CandidateMatch& c = r.candidates[i];
      if (c.is_original) continue;  // kept in full
      const int rank = c.rank;
      c = match_one(scene, c.material, r.scale, o, costs);
      c.rank = rank;
    }
  }
  for (std::size_t i = 0; i < r.candidates.size(); ++i) {
    if (i < kDetailedCandidates || r.candidates[i].is_original) add_restitution(scene, r.candidates[i], o, evaluator);
  }
  if (!original_passes) add_restitution(scene, *r.original, o, evaluator);
  mark_near_ties(r.candidates, o.near_tie_relative);
  propagate_uncertainty(scene, r.candidates, o, costs);
  for (const CandidateMatch& c : r.candidates) {
    if (c.is_original) r.original = c;
  }
  r.unknown_spreads = costs.used_spreads();
  return r;
}

}  // namespace grainscale
