#include "grainscale/collision.hpp"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode_ls.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "creep_manifold.hpp"
#include "grainscale/error.hpp"
#include "grainscale/numeric_format.hpp"
#include "small_vector_ops.hpp"
#include "sundials_handles.hpp"

namespace grainscale {

// ---------------------------------------------------------------------------------------------
// Formulation (DESIGN.md §6). With u = sqrt(x) and the Sundman time ds = u dsigma, Eq. (6)
// becomes the polynomial system
//   du/dsigma = v/2,   dv/dsigma = -(5/4) u^4 - beta u^2 v,   ds/dsigma = u,
//   dW/dsigma = beta u^2 v^2            (energy dissipated so far, dimensionless),
// u(0) = 0, v(0) = 1. The right-hand side is smooth at impact and separation (the sqrt(x)
// singularity of Eq. (6) is gone), so high-order Adams/BDF keep their order, and
// 1 - eps^2 = 2 W + u_end^5 holds without cancellation for tiny beta.
// Root functions (all reported only while decreasing):
//   0: the end of the collision — u (overlap criterion) or (5/4) u^2 + beta v (force criterion:
//      the force u ((5/4) u^2 + beta v) turns attractive);
//   1: v, the turning point (maximum overlap);
//   2: d force/d sigma (peak force);
//   3: overlap end only: the force bracket (5/4) u|u| + beta v, where the creeping phase begins
//      (dv/dsigma = 0: v has its most negative value and decays to -eps from there);
//   4: overlap end only, once creeping: the relative distance from the slow manifold
//      (src/creep_manifold.hpp) falls below its threshold; from there the end is known.
// ---------------------------------------------------------------------------------------------
namespace {

constexpr int kStates = static_cast<int>(detail::kSmallVectorLength);
enum State { U = 0, V = 1, S = 2, W = 3 };
constexpr int kRoots = 5;

struct Problem {
  double beta = 0.0;
  bool force_end = false;
  // The turning point and the force peak happen once; after they are found their root functions
  // are switched to a constant so that the rootfinder cannot trip over a zero that lingers
  // (at very large beta the peak-force function stays within rounding of zero for a while).
  bool turned = false;
  bool peaked = false;
  // Overlap end only: the force has turned attractive-in-principle, i.e. v has passed its most
  // negative value; from here the bodies creep apart and v decays monotonically to -eps.
  bool creeping = false;
  // While an end is being polished (below) no root is looked for.
  bool polishing = false;
  // Overlap end: watch the distance from the slow manifold (root 4), and its threshold.
  bool watch_manifold = false;
  double manifold_tol = 0.0;
};

// Scaled coordinates of the creeping phase (src/creep_manifold.hpp): y = beta^2 u = sqrt(X),
// P = dX/dT = beta^5 v.
double manifold_y(double u, double beta) { return beta * beta * u; }
double manifold_p(double v, double beta) { return beta * beta * beta * beta * beta * v; }

// Relative distance of (u, v) from the slow manifold; only meaningful for y >= kManifoldMinY.
double manifold_distance(double u, double v, double beta) {
  return manifold_p(v, beta) / detail::manifold_speed(manifold_y(u, beta)) - 1.0;
}

double dimensionless_force(double u, double v, double beta) {
  return u * (1.25 * u * u + beta * v);
}

// The right-hand side and root functions read the serial vectors' data directly (NV_DATA_S):
// the call through N_VGetArrayPointer was 5% of an ERK solve.
int rhs(sunrealtype, N_Vector y, N_Vector ydot, void* data) {
  const auto* p = static_cast<const Problem*>(data);
  const double* Y = NV_DATA_S(y);
  double* D = NV_DATA_S(ydot);
  const double u = Y[U], v = Y[V], u2 = u * u;
  D[U] = 0.5 * v;
  D[V] = -1.25 * u2 * u2 - p->beta * u2 * v;
  D[S] = u;
  D[W] = p->beta * u2 * v * v;
  return 0;
}

int jacobian(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector,
             N_Vector) {
  const auto* p = static_cast<const Problem*>(data);
  const double* Y = NV_DATA_S(y);
  const double u = Y[U], v = Y[V], b = p->beta;
  SUNMatZero(J);
  SM_ELEMENT_D(J, U, V) = 0.5;
  SM_ELEMENT_D(J, V, U) = -5.0 * u * u * u - 2.0 * b * u * v;
  SM_ELEMENT_D(J, V, V) = -b * u * u;
  SM_ELEMENT_D(J, S, U) = 1.0;
  SM_ELEMENT_D(J, W, U) = 2.0 * b * u * v * v;
  SM_ELEMENT_D(J, W, V) = 2.0 * b * u * u * v;
  return 0;
}

// Root 0, the end of the collision, and its rate d/dsigma.
double end_function(const double* Y, const Problem& p) {
  return p.force_end ? 1.25 * Y[U] * std::fabs(Y[U]) + p.beta * Y[V] : Y[U];
}

double end_function_rate(const double* Y, const Problem& p) {
  const double u = Y[U], v = Y[V], u2 = u * u;
  if (!p.force_end) return 0.5 * v;
  return 1.25 * std::fabs(u) * v + p.beta * (-1.25 * u2 * u2 - p.beta * u2 * v);
}

int roots(sunrealtype, N_Vector y, sunrealtype* g, void* data) {
  const auto* p = static_cast<const Problem*>(data);
  const double* Y = NV_DATA_S(y);
  if (p->polishing) {
    for (int i = 0; i < kRoots; ++i) g[i] = 1.0;
    return 0;
  }
  const double u = Y[U], v = Y[V], b = p->beta;
  // Force end: (5/4) u|u| + beta v equals the force bracket for u >= 0 and, unlike u^2, keeps
  // falling through u = 0, so a step that jumps over the root and the closing overlap at once
  // still shows a sign change.
  g[0] = end_function(Y, *p);
  g[1] = p->turned ? -1.0 : v;
  g[3] = (p->force_end || p->creeping) ? -1.0 : 1.25 * u * std::fabs(u) + b * v;
  g[4] = p->watch_manifold && manifold_y(u, b) >= detail::kManifoldMinY
             ? std::fabs(manifold_distance(u, v, b)) - p->manifold_tol
             : 1.0;
  // d/dsigma of the force f = (5/4) u^3 + beta u v.
  g[2] = p->peaked ? -1.0
                   : 1.875 * u * u * v + 0.5 * b * v * v - 1.25 * b * u * u * u * u * u -
                         b * b * u * u * u * v;
  return 0;
}

void capture_error(int code, const char* module, const char* function, char* msg, void* data) {
  auto* text = static_cast<std::string*>(data);
  *text = std::string(module) + "/" + function + " (flag " + std::to_string(code) + "): " + msg;
}

// Dimensionless time horizon in sigma. For large beta the overlap creeps back as
// x ~ exp(-5 s / (4 beta)) until inertia takes over near x ~ beta^-4, so sigma_end = int ds/u
// grows like a power of beta; the bound leaves a wide margin over the measured sigma_end.
double sigma_horizon(double beta) { return 100.0 * std::pow(1.0 + beta, 4.0) + 1000.0; }

constexpr double kBdfTighterBy = 0.1;
// From this y = beta^2 u at the creep start on, the overlap end continues on the slow manifold
// at once (the distance from it, 5/(4y), enters only through its corrected first order).
constexpr double kSettledY = 1e4;
// From this beta on, the force end's restitution is taken as (5/4) u^2 / beta (below).
constexpr double kForceEpsFromOverlapBeta = 100.0;

struct SolutionScale {
  double u = 1.0, v = 1.0;
};

// Conservative (smaller than actual) sizes of u and v near the end of the collision; measured
// against the high-precision table (tests/data/collision_reference.csv).
// From this beta on the compression is short and shallow (x_max ~ (3/(2 beta))^(2/3), so
// u ~ beta^-1/3, s ~ beta^-2/3, sigma ~ beta^-1/3) and the end speed small (force end:
// ~beta^-5/3): the absolute tolerances of u and s and the first step follow those sizes from the
// start. Below
// it the default set-up is kept (its accuracy is what the default-tolerance tests hold).
constexpr double kLargeBeta = 100.0;

struct CompressionScale {
  double u = 1.0, s = 1.0, sigma = 1.0;
};

CompressionScale compression_scale(double beta) {
  CompressionScale c;
  if (beta < kLargeBeta) return c;
  c.u = c.sigma = std::cbrt(1.0 / beta);
  c.s = c.u * c.u;
  return c;
}

SolutionScale solution_scale(double beta, EndCriterion criterion) {
  SolutionScale s;
  if (beta <= 1.0) return s;
  if (criterion == EndCriterion::overlap) {
    s.v = std::min(1.0, 10.0 * std::pow(beta, -5.0));
    s.u = std::min(1.0, std::pow(beta, -2.0));
  } else {
    s.v = std::min(1.0, 0.5 * std::pow(beta, -1.7));
  }
  return s;
}

void check_flag(int flag, const char* call) {
  if (flag < 0) throw SolverError(std::string("SUNDIALS call ") + call + " failed with flag " +
                                  std::to_string(flag));
}

}  // namespace

const char* to_string(EndCriterion c) { return c == EndCriterion::overlap ? "overlap" : "force"; }

const char* to_string(IntegrationMethod m) {
  switch (m) {
    case IntegrationMethod::adams: return "adams";
    case IntegrationMethod::bdf: return "bdf";
    case IntegrationMethod::adams_then_bdf: return "adams_then_bdf";
    case IntegrationMethod::erk: return "erk";
    case IntegrationMethod::erk_then_bdf: return "erk_then_bdf";
    case IntegrationMethod::automatic: return "automatic";
  }
  return "automatic";
}

const char* to_string(Termination t) {
  switch (t) {
    case Termination::ended: return "ended";
    case Termination::step_limit: return "step_limit";
    case Termination::horizon: return "horizon";
    case Termination::solver_failure: return "solver_failure";
  }
  return "solver_failure";
}

void CollisionOptions::validate() const {
  if (!(rel_tol > 1e-14 && rel_tol <= 1e-2)) {
    throw InputError("rel_tol = " + format_number(rel_tol) +
                     " is out of range: must lie in (1e-14, 1e-2]", "rel_tol");
  }
  if (!(abs_tol >= 0.0 && abs_tol <= 1e-2)) {
    throw InputError("abs_tol = " + format_number(abs_tol) +
                     " is out of range: must lie in [0, 1e-2] (0 selects rel_tol * 1e-3)");
  }
  if (!(bdf_from_beta > 0.0 && std::isfinite(bdf_from_beta))) {
    throw InputError("bdf_from_beta = " + format_number(bdf_from_beta) +
                     " is out of range: must be a finite number > 0");
  }
  if (!(bdf_from_beta_force > 0.0 && std::isfinite(bdf_from_beta_force))) {
    throw InputError("bdf_from_beta_force = " + format_number(bdf_from_beta_force) +
                     " is out of range: must be a finite number > 0");
  }
  if (!(erk_below_beta > 0.0)) {
    throw InputError("erk_below_beta = " + format_number(erk_below_beta) + " is out of range: must be > 0");
  }
  if (max_steps < 10) {
    throw InputError("max_steps = " + std::to_string(max_steps) + " is out of range: must be >= 10", "max_steps");
  }
}

// One integrator with its vectors and solvers, re-initialised per solve: CVODE (Adams or BDF),
// or ARKODE's ERKStep (`erk` set). Both share flag values (CV_ROOT_RETURN == ARK_ROOT_RETURN,
// CV_TOO_MUCH_WORK == ARK_TOO_MUCH_WORK, CV_ONE_STEP == ARK_ONE_STEP), so the solve loop below
// serves both through the few calls that differ.
struct Integrator {
  bool erk = false;
  detail::CvodeHandle mem;
  detail::ErkStepHandle erk_mem;
  detail::VectorHandle y, abstol;
  detail::MatrixHandle matrix;
  detail::LinearSolverHandle linear;
  detail::NonlinearSolverHandle nonlinear;
};

namespace {

// The calls in which CVODE and ERKStep differ.
void reinit(Integrator& in, double sigma0) {
  if (in.erk) {
    check_flag(ERKStepReInit(in.erk_mem.get(), rhs, sigma0, in.y.get()), "ERKStepReInit");
  } else {
    check_flag(CVodeReInit(in.mem.get(), sigma0, in.y.get()), "CVodeReInit");
  }
}

void set_tolerances(Integrator& in, double rel_tol) {
  if (in.erk) {
    check_flag(ERKStepSVtolerances(in.erk_mem.get(), rel_tol, in.abstol.get()), "ERKStepSVtolerances");
  } else {
    check_flag(CVodeSVtolerances(in.mem.get(), rel_tol, in.abstol.get()), "CVodeSVtolerances");
  }
}

// 0 lets the integrator estimate the first step.
void set_initial_step(Integrator& in, double step) {
  if (in.erk) {
    check_flag(ERKStepSetInitStep(in.erk_mem.get(), step), "ERKStepSetInitStep");
  } else {
    check_flag(CVodeSetInitStep(in.mem.get(), step), "CVodeSetInitStep");
  }
}

void set_max_steps(Integrator& in, long steps) {
  if (in.erk) {
    check_flag(ERKStepSetMaxNumSteps(in.erk_mem.get(), steps), "ERKStepSetMaxNumSteps");
  } else {
    check_flag(CVodeSetMaxNumSteps(in.mem.get(), steps), "CVodeSetMaxNumSteps");
  }
}

long steps_of(Integrator& in) {
  long v = 0;
  if (in.erk) {
    ERKStepGetNumSteps(in.erk_mem.get(), &v);
  } else {
    CVodeGetNumSteps(in.mem.get(), &v);
  }
  return v;
}

int advance(Integrator& in, double sigma_out, double* sigma, int mode) {
  return in.erk ? ERKStepEvolve(in.erk_mem.get(), sigma_out, in.y.get(), sigma, mode)
                : CVode(in.mem.get(), sigma_out, in.y.get(), sigma, mode);
}

void root_info(Integrator& in, int* found) {
  if (in.erk) {
    ERKStepGetRootInfo(in.erk_mem.get(), found);
  } else {
    CVodeGetRootInfo(in.mem.get(), found);
  }
}

void add_stats(Integrator& in, bool bdf, SolverStats& st) {
  long v = 0;
  if (in.erk) {
    void* m = in.erk_mem.get();
    ERKStepGetNumSteps(m, &v); st.steps += v;
    ERKStepGetNumRhsEvals(m, &v); st.rhs_evals += v;
    ERKStepGetNumErrTestFails(m, &v); st.error_test_failures += v;
    ERKStepGetNumGEvals(m, &v); st.root_evals += v;
    return;
  }
  void* m = in.mem.get();
  CVodeGetNumSteps(m, &v); st.steps += v;
  CVodeGetNumRhsEvals(m, &v); st.rhs_evals += v;
  CVodeGetNumErrTestFails(m, &v); st.error_test_failures += v;
  CVodeGetNumNonlinSolvIters(m, &v); st.nonlinear_iterations += v;
  CVodeGetNumNonlinSolvConvFails(m, &v); st.nonlinear_failures += v;
  CVodeGetNumGEvals(m, &v); st.root_evals += v;
  if (bdf) {
    CVodeGetNumJacEvals(m, &v);
    st.jacobian_evals += v;
  }
}

}  // namespace

struct CollisionSolver::Impl {
  CollisionOptions options;
  detail::ContextHandle context;
  Integrator adams, bdf, erk;
  Problem problem;
  std::string last_error;
  // The creeping phase's scaled, tighter tolerances (below); switched off only for a retry.
  bool creep_tightening = true;

  explicit Impl(const CollisionOptions& o) : options(o) {
    options.validate();
    SUNContext ctx = nullptr;
    if (SUNContext_Create(nullptr, &ctx) != 0) throw SolverError("SUNContext_Create failed");
    context = detail::ContextHandle(ctx);
  }

  Integrator& integrator(IntegrationMethod m) {
    if (m == IntegrationMethod::erk) {
      if (!erk.erk_mem) create_erk(erk);
      return erk;
    }
    Integrator& it = (m == IntegrationMethod::bdf) ? bdf : adams;
    if (!it.mem) create(it, m);
    return it;
  }

  void create_vectors(Integrator& it) {
    SUNContext ctx = context.get();
    it.y = detail::VectorHandle(N_VNew_Serial(kStates, ctx));
    it.abstol = detail::VectorHandle(N_VNew_Serial(kStates, ctx));
    if (!it.y || !it.abstol) throw SolverError("N_VNew_Serial failed");
    // For four states CVODE's cost is mostly vector-kernel overhead: use fixed-length kernels.
    detail::install_small_vector_ops(it.y.get());
    detail::install_small_vector_ops(it.abstol.get());
    N_VConst(0.0, it.y.get());
    N_VGetArrayPointer(it.y.get())[V] = 1.0;
  }

  // ARKODE ERKStep with Fehlberg's 13-stage 8th-order pair (embedded 7th order): the
  // regularised system is polynomial and, up to the creeping phase, not stiff, where a high
  // order explicit method takes the fewest right-hand-side evaluations (docs/PERFORMANCE.md).
  void create_erk(Integrator& it) {
    create_vectors(it);
    it.erk = true;
    it.erk_mem = detail::ErkStepHandle(ERKStepCreate(rhs, 0.0, it.y.get(), context.get()));
    if (!it.erk_mem) throw SolverError("ERKStepCreate failed");
    void* mem = it.erk_mem.get();
    check_flag(ERKStepSetErrHandlerFn(mem, capture_error, &last_error), "ERKStepSetErrHandlerFn");
    check_flag(ERKStepSetTableNum(mem, ARKODE_FEHLBERG_13_7_8), "ERKStepSetTableNum");
    // Cubic Hermite dense output: it only places the roots, and the states that matter there
    // are recomputed with the full method (`land_exactly`); degree 5 costs two extra
    // right-hand sides per interpolation and made a solve 15% slower (docs/PERFORMANCE.md).
    check_flag(ERKStepSetInterpolantDegree(mem, 3), "ERKStepSetInterpolantDegree");
    // The PID step controller with ARKODE's generic parameters: at rel-tol 1e-8 over beta in
    // {0.01 .. 10}, 56 steps per solve against 64 with ERKStep's own defaults and 59-86 with
    // the other controllers (docs/PERFORMANCE.md).
    check_flag(ERKStepSetAdaptivityMethod(mem, 0, 1, 0, nullptr), "ERKStepSetAdaptivityMethod");
    check_flag(ERKStepSetUserData(mem, &problem), "ERKStepSetUserData");
    check_flag(ERKStepRootInit(mem, kRoots, roots), "ERKStepRootInit");
    int directions[kRoots] = {-1, -1, -1, -1, -1};
    check_flag(ERKStepSetRootDirection(mem, directions), "ERKStepSetRootDirection");
    check_flag(ERKStepSetNoInactiveRootWarn(mem), "ERKStepSetNoInactiveRootWarn");
  }

  void create(Integrator& it, IntegrationMethod m) {
    SUNContext ctx = context.get();
    create_vectors(it);
    it.mem = detail::CvodeHandle(CVodeCreate(m == IntegrationMethod::bdf ? CV_BDF : CV_ADAMS, ctx));
    if (!it.mem) throw SolverError("CVodeCreate failed");
    void* mem = it.mem.get();
    check_flag(CVodeSetErrHandlerFn(mem, capture_error, &last_error), "CVodeSetErrHandlerFn");
    check_flag(CVodeInit(mem, rhs, 0.0, it.y.get()), "CVodeInit");
    check_flag(CVodeSetUserData(mem, &problem), "CVodeSetUserData");
    check_flag(CVodeRootInit(mem, kRoots, roots), "CVodeRootInit");
    int directions[kRoots] = {-1, -1, -1, -1, -1};
    check_flag(CVodeSetRootDirection(mem, directions), "CVodeSetRootDirection");
    check_flag(CVodeSetNoInactiveRootWarn(mem), "CVodeSetNoInactiveRootWarn");
    if (m == IntegrationMethod::bdf) {
      it.matrix = detail::MatrixHandle(SUNDenseMatrix(kStates, kStates, ctx));
      it.linear = detail::LinearSolverHandle(SUNLinSol_Dense(it.y.get(), it.matrix.get(), ctx));
      if (!it.matrix || !it.linear) throw SolverError("SUNDenseMatrix/SUNLinSol_Dense failed");
      check_flag(CVodeSetLinearSolver(mem, it.linear.get(), it.matrix.get()), "CVodeSetLinearSolver");
      check_flag(CVodeSetJacFn(mem, jacobian), "CVodeSetJacFn");
    } else {
      // Small beta is not stiff: fixed-point iteration needs no Jacobian or linear solve.
      it.nonlinear = detail::NonlinearSolverHandle(SUNNonlinSol_FixedPoint(it.y.get(), 0, ctx));
      if (!it.nonlinear) throw SolverError("SUNNonlinSol_FixedPoint failed");
      check_flag(CVodeSetNonlinearSolver(mem, it.nonlinear.get()), "CVodeSetNonlinearSolver");
    }
  }

  IntegrationMethod choose(double beta, EndCriterion criterion) const {
    if (options.method != IntegrationMethod::automatic) return options.method;
    // Up to the creeping phase the system is smooth and not stiff: the 8th-order explicit pair
    // takes the fewest steps (docs/PERFORMANCE.md), up to erk_below_beta, where the exponential
    // approach to the turning point starts to hold it to stability-limited steps (Adams then).
    // The force end comes before the creeping phase.
    // Below rel-tol 1e-12 the explicit pair's error test meets its round-off (a 13-stage step sums
    // terms far larger than the error it must resolve) and fails with |h| = hmin (the
    // similarity engine solves at 5e-14): CVODE there.
    const bool explicit_ok = beta < options.erk_below_beta && options.rel_tol >= 1e-12;
    if (criterion == EndCriterion::force) {
      if (beta >= options.bdf_from_beta_force) return IntegrationMethod::bdf;
      return explicit_ok ? IntegrationMethod::erk : IntegrationMethod::adams;
    }
    // With the slow manifold the creep integrated is only the short relaxation onto it, where
    // ERK was measured faster than BDF (beta = 10, rel-tol 1e-8: 96 steps, 94 us against 189
    // steps, 152 us); BDF is for the whole creep.
    if (beta < options.bdf_from_beta || options.creep_on_slow_manifold) {
      return explicit_ok ? IntegrationMethod::erk : IntegrationMethod::adams;
    }
    return explicit_ok ? IntegrationMethod::erk_then_bdf : IntegrationMethod::adams_then_bdf;
  }

  // `max_steps` is the step budget of this attempt (what a failed first attempt left of
  // options.max_steps, for a retry).
  CollisionResult solve(double beta, EndCriterion criterion, std::vector<TrajectorySample>* traj,
                        long max_steps);
};

CollisionResult CollisionSolver::Impl::solve(double beta, EndCriterion criterion,
                                             std::vector<TrajectorySample>* traj, long max_steps) {
  if (!(std::isfinite(beta) && beta >= 0.0)) {
    throw InputError("beta = " + format_number(beta) + " is out of range: must be a finite number >= 0");
  }
  CollisionResult r;
  r.criterion = criterion;
  r.beta = beta;
  problem.beta = beta;
  // With beta = 0 the force never turns attractive before the overlap closes: both ends agree.
  problem.force_end = (criterion == EndCriterion::force) && beta > 0.0;
  problem.turned = problem.peaked = problem.creeping = problem.watch_manifold = false;
  // The end is known once the creep has settled within this relative distance of the slow
  // manifold: the first-order effect of the distance on the time to exit is corrected for, the
  // second-order one is below (1e-4)^2 / kManifoldMinY in T, and on the exit speed the distance
  // acts damped by exp(-(8/5) (y - 2)) <= 3e-6 (src/creep_manifold.hpp).
  problem.manifold_tol = std::clamp(100.0 * options.rel_tol, 1e-10, 1e-4);
  const bool use_manifold = criterion == EndCriterion::overlap && options.creep_on_slow_manifold;
  bool on_manifold = false;
  double manifold_end_s = 0.0;

  const IntegrationMethod method = choose(beta, criterion);
  const bool switch_to_bdf =
      method == IntegrationMethod::adams_then_bdf || method == IntegrationMethod::erk_then_bdf;
  bool creep_started = false;
  const bool erk_first = method == IntegrationMethod::erk || method == IntegrationMethod::erk_then_bdf;
  Integrator* it = &integrator(method == IntegrationMethod::bdf ? IntegrationMethod::bdf
                               : erk_first                      ? IntegrationMethod::erk
                                                                : IntegrationMethod::adams);
  double* Y = N_VGetArrayPointer(it->y.get());
  Y[U] = 0.0; Y[V] = 1.0; Y[S] = 0.0; Y[W] = 0.0;

  const double rtol = options.rel_tol;
  const double atol = options.abs_tol > 0.0 ? options.abs_tol : rtol * 1e-3;
  auto phase_tolerances = [&](Integrator& in, bool bdf) {
    // BDF (order <= 5) over the long creeping phase accumulates global error of 15-50 times its
    // local tolerance (measured against the reference table); a tenfold tighter local tolerance
    // brings the restitution error back to the requested size.
    const double tighter = bdf && creep_tightening ? kBdfTighterBy : 1.0;
    const double phase_rtol = rtol * tighter;
    const double phase_atol = atol * tighter;
    double* A = N_VGetArrayPointer(in.abstol.get());
    // u and v end far below 1 at large beta (overlap end: eps = 10.07 beta^-5, u ~ beta^-2 in
    // the last, inertial stage; force end: eps ~ beta^-1.7): absolute tolerances scaled to those
    // sizes keep the small final speed accurate in relative terms.
    const SolutionScale scale =
        problem.creeping && creep_tightening ? solution_scale(beta, criterion) : SolutionScale{};
    const CompressionScale c = compression_scale(beta);
    A[U] = phase_atol * std::min(scale.u, c.u);
    // Not c.v: holding v to relative accuracy while it decays exponentially towards the
    // turning point would cost thousands of steps, and the force end's restitution is taken
    // from u (below), the overlap end's from the slow manifold.
    A[V] = phase_atol * scale.v;
    A[S] = phase_atol * c.s;
    // W is of order beta for small beta: an absolute tolerance relative to that keeps
    // 1 - eps^2 accurate in relative terms down to beta = 1e-12 and below.
    A[W] = std::max(phase_atol * std::min(beta, 1.0), 1e-300);
    set_tolerances(in, phase_rtol);
  };
  auto start = [&](Integrator& in, double sigma0, bool bdf) {
    reinit(in, sigma0);
    phase_tolerances(in, bdf);
    set_max_steps(in, max_steps);
  };
  SolverStats& st = r.solver;
  auto collect = [&](Integrator& in, bool bdf) { add_stats(in, bdf, st); };

  last_error.clear();
  bool on_bdf = method == IntegrationMethod::bdf;
  start(*it, 0.0, on_bdf);
  // At large beta the estimate of the first step sees u = 0 and dv/dsigma = 0 at impact and
  // takes a step as long as the whole compression. The step set instead is a small part of the
  // compression, and short enough for the first error test: W ~ beta sigma^3 / 12 starts from 0
  // and is held to its absolute tolerance (1e-30 under pure relative control).
  // ERKStep's own estimate, at any beta, is about 1e-22 (all but one derivative vanish at
  // impact) and cost a dozen steps of growth.
  if (beta >= kLargeBeta || it->erk) {
    const double w_tol = N_VGetArrayPointer(it->abstol.get())[W];
    const double part = it->erk ? 1e-2 : 1e-4;
    set_initial_step(*it, std::min(part * compression_scale(beta).sigma,
                                   beta > 0.0 ? 0.5 * std::cbrt(w_tol / beta) : 1.0));
  } else {
    set_initial_step(*it, 0.0);
  }

  const double horizon = sigma_horizon(beta);
  // ERKStep runs step by step, so that the last step's end (an exact point of the solution,
  // unlike the root found by interpolation inside a step) is at hand for `land_exactly`.
  auto mode = [&] { return (traj || it->erk) ? CV_ONE_STEP : CV_NORMAL; };
  double step_sigma = 0.0;
  double step_y[kStates] = {Y[U], Y[V], Y[S], Y[W]};
  if (traj) {
    traj->clear();
    traj->push_back({0.0, 0.0, 1.0, 0.0});
  }
  double sigma = 0.0;
  double max_overlap = 0.0, peak_force = 0.0;
  r.termination = Termination::solver_failure;
  // max_steps bounds the whole collision: every CVode call (one per root, restart or trajectory
  // sample) may only take what is left of it.
  auto steps_taken = [&] { return st.steps + steps_of(*it); };
  // Ends the collision from (u, v, s) near the slow manifold; p is the scaled speed to use.
  auto finish_on_manifold = [&](double p) {
    manifold_end_s = Y[S] + beta * detail::time_to_exit_near_manifold(manifold_y(Y[U], beta), p);
    on_manifold = true;
    r.ended = true;
    r.termination = Termination::ended;
  };
  // ERKStep's roots and the state there come from its dense output (cubic Hermite, below the
  // method's order 8: maximum overlap 5e-9 off at rel-tol 1e-11; degree 5 left the force end's
  // time 1.6e-9 off). At every root, integrate again from the last step's end to the root with
  // the full method, then (at the end root) Newton steps in sigma on the end function, with the
  // roots switched off; the integration goes on from there with the step size it had.
  auto land_exactly = [&](bool on_end_root) {
    if (!it->erk) return;
    double last_step = 0.0;
    ERKStepGetLastStep(it->erk_mem.get(), &last_step);
    problem.polishing = true;
    const double root_sigma = sigma;
    std::copy(step_y, step_y + kStates, Y);
    double from = step_sigma, target = root_sigma;
    for (int k = 0; k < 4; ++k) {
      // One step of exactly target - from (forwards or backwards), accepted as the last step
      // was; the output time is then a step end, not an interpolated point.
      check_flag(ERKStepReset(it->erk_mem.get(), from, it->y.get()), "ERKStepReset");
      set_initial_step(*it, target - from);
      if (advance(*it, target, &sigma, CV_NORMAL) < 0) break;
      from = sigma;
      if (!on_end_root) break;
      const double step = -end_function(Y, problem) / end_function_rate(Y, problem);
      if (!(std::fabs(step) > 1e-15 * sigma)) break;
      target = sigma + step;
    }
    problem.polishing = false;
    step_sigma = sigma;
    std::copy(Y, Y + kStates, step_y);
    check_flag(ERKStepReset(it->erk_mem.get(), sigma, it->y.get()), "ERKStepReset");
    set_initial_step(*it, last_step);
  };
  for (;;) {
    const long steps_left = max_steps - steps_taken();
    int flag = CV_TOO_MUCH_WORK;
    if (steps_left > 0) {
      set_max_steps(*it, steps_left);
      flag = advance(*it, horizon, &sigma, mode());
    }
    if (flag == CV_SUCCESS && it->erk) {
      step_sigma = sigma;
      std::copy(Y, Y + kStates, step_y);
    }
    if (flag == CV_ROOT_RETURN) {
      int found[kRoots] = {0, 0, 0, 0, 0};
      root_info(*it, found);
      // Only where a value is taken or the integration restarts (below): a needless reset at the
      // creep start of a small-beta overlap end (beta = 0.01, rel-tol 1e-11) left ERKStep
      // failing its error test near u = 0.
      const SolutionScale cs = creep_tightening ? solution_scale(beta, criterion) : SolutionScale{};
      const bool restarts = (switch_to_bdf && !on_bdf) || cs.u != 1.0 || cs.v != 1.0 || on_bdf;
      const bool takes_values =
          found[0] || found[1] || found[2] || found[4] ||
          (found[3] && (restarts || (use_manifold && manifold_y(Y[U], beta) >= detail::kManifoldMinY)));
      if (takes_values) land_exactly(found[0] != 0);
      if (found[1]) {
        max_overlap = Y[U] * Y[U];
        problem.turned = true;
      }
      if (found[2]) {
        peak_force = dimensionless_force(Y[U], Y[V], beta);
        problem.peaked = true;
      }
      if (found[3]) {
        problem.creeping = true;
        const double y = manifold_y(Y[U], beta);
        if (use_manifold && y >= kSettledY) {
          // At the creep start the force bracket is zero, P = -(5/4) X exactly (v itself is
          // below its absolute tolerance at very large beta); the distance 5/(4y) is first order.
          finish_on_manifold(-1.25 * y * y);
        } else if (use_manifold && y >= detail::kManifoldMinY) {
          if (std::fabs(manifold_distance(Y[U], Y[V], beta)) <= problem.manifold_tol) {
            finish_on_manifold(manifold_p(Y[V], beta));
          } else {
            problem.watch_manifold = true;
          }
        }
      }
      if (found[4] && !on_manifold) finish_on_manifold(manifold_p(Y[V], beta));
      if (found[0]) {
        r.ended = true;
        r.termination = Termination::ended;
      }
    } else if (flag == CV_TOO_MUCH_WORK) {
      r.termination = Termination::step_limit;
      r.message = "the collision did not end within max_steps = " +
                  std::to_string(options.max_steps) + " integrator steps (at s = " +
                  format_number(Y[S]) + ", overlap " + format_number(Y[U] * Y[U]) + ")";
    } else if (flag < 0) {
      r.termination = Termination::solver_failure;
      r.message = std::string(it->erk ? "ARKODE ERKStep" : "CVODE") + " failed: " + (last_error.empty() ? "flag " + std::to_string(flag) : last_error);
    } else if (sigma >= horizon) {
      r.termination = Termination::horizon;
      r.message = "the collision did not end within the time horizon (sigma = " +
                  format_number(horizon) + ", s = " + format_number(Y[S]) + ")";
    }
    if (traj && flag >= 0) {
      // v = dx/ds: the overlap rate in units of the impact speed.
      traj->push_back({Y[S], Y[U] * Y[U], Y[V], dimensionless_force(Y[U], Y[V], beta)});
    }
    if (r.ended || flag < 0 || (flag != CV_ROOT_RETURN && sigma >= horizon)) break;
    const SolutionScale creep_scale =
        creep_tightening ? solution_scale(beta, criterion) : SolutionScale{};
    const bool creep_changes_something =
        (switch_to_bdf && !on_bdf) || creep_scale.u != 1.0 || creep_scale.v != 1.0 || on_bdf;
    if (flag == CV_ROOT_RETURN && problem.creeping && !creep_started && creep_changes_something) {
      // Adams then BDF: the compression is cheap for Adams; the creeping phase is stiff for it
      // (eigenvalue -beta u^2 in sigma), BDF takes over. Either way the tolerances now follow
      // the small sizes u and v decay to.
      // CVODE cannot change tolerances in mid-integration (CVodeSVtolerances needs the set-up
      // that only a (re)initialisation does), so the integrator restarts from the current state.
      creep_started = true;
      collect(*it, on_bdf);
      if (switch_to_bdf && !on_bdf) {
        Integrator& next = integrator(IntegrationMethod::bdf);
        N_VScale(1.0, it->y.get(), next.y.get());
        it = &next;
        Y = N_VGetArrayPointer(it->y.get());
        on_bdf = true;
      }
      start(*it, sigma, on_bdf);
      step_sigma = sigma;
      std::copy(Y, Y + kStates, step_y);
    }
  }

  if (on_manifold) {
    // eps = V* beta^-5 (src/creep_manifold.hpp); 1 - eps^2 is then exact in double precision.
    r.restitution = detail::manifold_exit_speed() / (beta * beta * beta * beta * beta);
    r.dissipated_fraction = 1.0 - r.restitution * r.restitution;
    r.duration = manifold_end_s;
    r.max_overlap = max_overlap;
    r.peak_force = peak_force;
    if (traj) traj->push_back({r.duration, 0.0, -r.restitution, 0.0});
    r.solver.slow_manifold = true;
  } else if (r.ended) {
    const double u5 = Y[U] * Y[U] * Y[U] * Y[U] * Y[U];
    r.dissipated_fraction = 2.0 * Y[W] + (problem.force_end ? u5 : 0.0);
    // Two estimates of eps: the final speed -v, and the energy balance eps^2 = 1 - D
    // (DESIGN.md §2). D is a quadrature of a positive integrand, accurate in relative terms, so
    // sqrt(1 - D) is the sharper estimate while D is small (its error is D/(2 eps^2) times D's
    // relative error; exact for beta = 0); when eps itself is small only -v can resolve it.
    // Force end at large beta: -v is tiny (beta^-5/3) and only absolutely accurate; at the root
    // the bracket is zero, -v = (5/4) u^2 / beta, where u is accurate in relative terms.
    const double eps_from_speed =
        problem.force_end && beta >= kForceEpsFromOverlapBeta ? 1.25 * Y[U] * Y[U] / beta : -Y[V];
    r.restitution = r.dissipated_fraction < 0.5 ? std::sqrt(1.0 - r.dissipated_fraction)
                                                : eps_from_speed;
    r.duration = Y[S];
    r.max_overlap = max_overlap;
    r.peak_force = peak_force;
  }
  collect(*it, on_bdf);
  st.method = method;
  st.rel_tol = rtol;
  st.abs_tol = atol;
  return r;
}

CollisionSolver::CollisionSolver(CollisionOptions options)
    : impl_(std::make_unique<Impl>(options)) {}
CollisionSolver::~CollisionSolver() = default;
CollisionSolver::CollisionSolver(CollisionSolver&&) noexcept = default;
CollisionSolver& CollisionSolver::operator=(CollisionSolver&&) noexcept = default;

const CollisionOptions& CollisionSolver::options() const { return impl_->options; }

namespace {

// A result whose values left double precision is not a result: beta far beyond the model's range
// (a creep longer than the largest double, a force below the smallest) becomes a reported
// failure in the project's words rather than an "ended" collision with inf or 0 in it.
void refuse_unrepresentable(CollisionResult& r, const char* what) {
  r.ended = false;
  r.termination = Termination::solver_failure;
  r.message = "beta = " + format_number(r.beta) + ": the collision's " + what +
              " cannot be represented in double precision (beta is far beyond the range the model is "
              "tested for, 0 to 1e10; docs/collision.md)";
}

}  // namespace

CollisionResult CollisionSolver::solve(double beta, EndCriterion criterion,
                                       std::vector<TrajectorySample>* trajectory) {
  CollisionResult r = solve_once(beta, criterion, trajectory);
  if (r.ended && !(r.max_overlap > 0.0) && r.solver.method != IntegrationMethod::adams) {
    // ERKStep can step over the turning-point root at beta below ~1e-10 (the overlap's maximum is
    // then never taken); CVODE Adams does not: solve again with it.
    Impl& im = *impl_;
    const IntegrationMethod kept = im.options.method;
    im.options.method = IntegrationMethod::adams;
    try {
      r = solve_once(beta, criterion, trajectory);
    } catch (...) {
      im.options.method = kept;
      throw;
    }
    im.options.method = kept;
  }
  if (r.ended && !(std::isfinite(r.duration) && r.duration > 0.0 && std::isfinite(r.max_overlap) &&
                   r.max_overlap > 0.0 && std::isfinite(r.peak_force) && r.peak_force > 0.0 &&
                   std::isfinite(r.restitution))) {
    refuse_unrepresentable(r, "dimensionless duration, overlap or force");
  }
  return r;
}

CollisionResult CollisionSolver::solve_once(double beta, EndCriterion criterion,
                                            std::vector<TrajectorySample>* trajectory) {
  Impl& im = *impl_;
  const long budget = im.options.max_steps;
  CollisionResult r = im.solve(beta, criterion, trajectory, budget);
  if (r.termination != Termination::solver_failure || criterion != EndCriterion::overlap) return r;

  // At beta >~ 1e5 CVODE can fail its error test under the creeping phase's tightened
  // tolerances; the plain tolerances still end the collision (less accurately in relative terms
  // for the tiny final speed), so retry and say so. Fixed-point Adams can fail at once at
  // beta >~ 1e7; BDF with Newton iteration does not, so a second retry uses BDF. All attempts
  // share options.max_steps: the step limit bounds the whole call, retries included.
  const std::string first = r.message;
  long steps = r.solver.steps, rhs_evals = r.solver.rhs_evals;
  struct Restore {  // the options a retry changes come back even if it throws
    Impl& im;
    IntegrationMethod method;
    ~Restore() {
      im.creep_tightening = true;
      im.options.method = method;
    }
  } restore{im, im.options.method};
  im.creep_tightening = false;
  const bool bdf_retry_possible = im.options.method != IntegrationMethod::bdf;
  for (int attempt = 0; attempt < (bdf_retry_possible ? 2 : 1) && !r.ended; ++attempt) {
    if (budget - steps < 1) break;
    if (attempt == 1) im.options.method = IntegrationMethod::bdf;
    r = im.solve(beta, criterion, trajectory, budget - steps);
    steps += r.solver.steps;
    rhs_evals += r.solver.rhs_evals;
  }
  if (r.ended) {
    r.message = "retried without the creeping phase's tightened tolerances after: " + first;
  } else if (r.termination == Termination::solver_failure) {
    r.message = first;
  }
  r.solver.steps = steps;
  r.solver.rhs_evals = rhs_evals;
  return r;
}

PhysicalCollision collide(const ContactPair& pair, double impact_speed_m_s, EndCriterion criterion,
                          CollisionSolver& solver) {
  PhysicalCollision c;
  c.scales = collision_scales(pair, impact_speed_m_s);
  c.result = solver.solve(c.scales.beta, criterion);
  c.duration_s = c.result.duration * c.scales.tau0_s;
  c.max_overlap_m = c.result.max_overlap * c.scales.xi0_m;
  c.peak_force_n = c.result.peak_force * c.scales.force0_n;
  if (c.result.ended && !(std::isfinite(c.duration_s) && c.duration_s > 0.0 && std::isfinite(c.max_overlap_m) &&
                          c.max_overlap_m > 0.0 && std::isfinite(c.peak_force_n) && c.peak_force_n > 0.0)) {
    refuse_unrepresentable(c.result, "SI duration, overlap or force");
  }
  return c;
}

}  // namespace grainscale
