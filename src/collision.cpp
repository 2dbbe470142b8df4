#include "grainscale/collision.hpp"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode_ls.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "creep_manifold.hpp"
#include "rk_table.hpp"
#include "grainscale/error.hpp"
#include "grainscale/numeric_format.hpp"
#include "small_vector_ops.hpp"
#include "sundials_handles.hpp"

namespace grainscale {

// ---------------------------------------------------------------------------------------------
// Formulation (docs/model.md §6). With u = sqrt(x) and the Sundman time ds = u dsigma, Eq. (6)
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

double dimensionless_force(double u, double v, double beta) { return u * (1.25 * u * u + beta * v); }

void rhs_values(const Problem& p, const double* Y, double* D) {
  const double u = Y[U], v = Y[V], u2 = u * u;
  D[U] = 0.5 * v;
  D[V] = -1.25 * u2 * u2 - p.beta * u2 * v;
  D[S] = u;
  D[W] = p.beta * u2 * v * v;
}

// The right-hand side and root functions read the serial vectors' data directly (NV_DATA_S):
// the call through N_VGetArrayPointer was 5% of an ERK solve.
int rhs(sunrealtype, N_Vector y, N_Vector ydot, void* data) {
  rhs_values(*static_cast<const Problem*>(data), NV_DATA_S(y), NV_DATA_S(ydot));
  return 0;
}

int jacobian(sunrealtype, N_Vector y, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector, N_Vector) {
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

void root_values(const Problem& p, const double* Y, double* g) {
  if (p.polishing) {
    for (int i = 0; i < kRoots; ++i) g[i] = 1.0;
    return;
  }
  const double u = Y[U], v = Y[V], b = p.beta;
  // Force end: (5/4) u|u| + beta v equals the force bracket for u >= 0 and, unlike u^2, keeps
  // falling through u = 0, so a step that jumps over the root and the closing overlap at once
  // still shows a sign change.
  g[0] = end_function(Y, p);
  g[1] = p.turned ? -1.0 : v;
  g[3] = (p.force_end || p.creeping) ? -1.0 : 1.25 * u * std::fabs(u) + b * v;
  g[4] = p.watch_manifold && manifold_y(u, b) >= detail::kManifoldMinY
             ? std::fabs(manifold_distance(u, v, b)) - p.manifold_tol
             : 1.0;
  // d/dsigma of the force f = (5/4) u^3 + beta u v.
  g[2] = p.peaked ? -1.0 : 1.875 * u * u * v + 0.5 * b * v * v - 1.25 * b * u * u * u * u * u - b * b * u * u * u * v;
}

int roots(sunrealtype, N_Vector y, sunrealtype* g, void* data) {
  root_values(*static_cast<const Problem*>(data), NV_DATA_S(y), g);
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
// rk_table holds its local error estimate to a tenth of the tolerances. Measured against the
// 30-digit table at rel-tol 1e-8 (beta 0.01 .. 10, both ends; bench/bench_collision.cpp): with the
// tolerances as given, 27 steps per solve and a duration error up to 5.5e-9 (beta = 10, force
// end); with a tenth, 32 steps and at most 6.3e-10 in duration, 1.3e-10 in restitution, so that
// a rel-tol keeps about the accuracy it gives CVODE and ERKStep (a third: 1.8e-9; a hundredth
// with Verner 8(5)6 instead: 92 steps, 9.4 us against 5.7 us).
constexpr double kRkTableTighterBy = 0.1;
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
  if (flag < 0) throw SolverError(std::string("SUNDIALS call ") + call + " failed with flag " + std::to_string(flag));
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
    case IntegrationMethod::rk_table: return "rk_table";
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
    throw InputError("rel_tol = " + format_number(rel_tol) + " is out of range: must lie in (1e-14, 1e-2]", "rel_tol");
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
    ERKStepGetNumSteps(m, &v);
    st.steps += v;
    ERKStepGetNumRhsEvals(m, &v);
    st.rhs_evals += v;
    ERKStepGetNumErrTestFails(m, &v);
    st.error_test_failures += v;
    ERKStepGetNumGEvals(m, &v);
    st.root_evals += v;
    return;
  }
  void* m = in.mem.get();
  CVodeGetNumSteps(m, &v);
  st.steps += v;
  CVodeGetNumRhsEvals(m, &v);
  st.rhs_evals += v;
  CVodeGetNumErrTestFails(m, &v);
  st.error_test_failures += v;
  CVodeGetNumNonlinSolvIters(m, &v);
  st.nonlinear_iterations += v;
  CVodeGetNumNonlinSolvConvFails(m, &v);
  st.nonlinear_failures += v;
  CVodeGetNumGEvals(m, &v);
  st.root_evals += v;
  if (bdf) {
    CVodeGetNumJacEvals(m, &v);
    st.jacobian_evals += v;
  }
}

}  // namespace

namespace {

// The tolerances of the current phase: writes the absolute tolerance of each state to A and
// returns the relative one.
double phase_tolerances(double* A, double beta, EndCriterion criterion, const Problem& problem, bool creep_tightening,
                        double rtol, double atol, bool bdf) {
  // BDF (order <= 5) over the long creeping phase accumulates global error of 15-50 times its
  // local tolerance (measured against the reference table); a tenfold tighter local tolerance
  // brings the restitution error back to the requested size.
  const double tighter = bdf && creep_tightening ? kBdfTighterBy : 1.0;
  const double phase_rtol = rtol * tighter;
  const double phase_atol = atol * tighter;
  // u and v end far below 1 at large beta (overlap end: eps = 10.07 beta^-5, u ~ beta^-2 in
  // the last, inertial stage; force end: eps ~ beta^-1.7): absolute tolerances scaled to those
  // sizes keep the small final speed accurate in relative terms.
  const SolutionScale scale = problem.creeping && creep_tightening ? solution_scale(beta, criterion) : SolutionScale{};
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
  return phase_rtol;
}

// The first step at impact: the integrators' own estimates see u = 0 and dv/dsigma = 0 there.
// At large beta CVODE's takes a step as long as the whole compression; ERKStep's, at any beta,
// is about 1e-22 (all but one derivative vanish at impact) and cost a dozen steps of growth. The
// step set instead is a small part of the compression (`part`), and short enough for the first
// error test: W ~ beta sigma^3 / 12 starts from 0 and is held to its absolute tolerance w_tol
// (1e-30 under pure relative control).
double first_step(double beta, double part, double w_tol) {
  return std::min(part * compression_scale(beta).sigma, beta > 0.0 ? 0.5 * std::cbrt(w_tol / beta) : 1.0);
}

// What the roots found so far have established.
struct Events {
  double max_overlap = 0.0;
  double peak_force = 0.0;
  bool on_manifold = false;  ///< the end was taken from the slow manifold, at manifold_end_s
  double manifold_end_s = 0.0;
  bool ended = false;
};

// The roots `found` at the state Y (root functions in the header comment), shared by the
// SUNDIALS integrators and rk_table.
void take_roots(const int* found, const double* Y, Problem& problem, bool use_manifold, Events& ev) {
  const double beta = problem.beta;
  // Ends the collision from (u, v, s) near the slow manifold; p is the scaled speed to use.
  auto finish_on_manifold = [&](double p) {
    ev.manifold_end_s = Y[S] + beta * detail::time_to_exit_near_manifold(manifold_y(Y[U], beta), p);
    ev.on_manifold = true;
    ev.ended = true;
  };
  if (found[1]) {
    ev.max_overlap = Y[U] * Y[U];
    problem.turned = true;
  }
  if (found[2]) {
    ev.peak_force = dimensionless_force(Y[U], Y[V], beta);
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
  if (found[4] && !ev.on_manifold) finish_on_manifold(manifold_p(Y[V], beta));
  if (found[0]) ev.ended = true;
}

// The result fields from the state at the end (or from the slow manifold).
void assemble_result(CollisionResult& r, const double* Y, const Problem& problem, const Events& ev,
                     std::vector<TrajectorySample>* traj) {
  const double beta = problem.beta;
  if (ev.on_manifold) {
    // eps = V* beta^-5 (src/creep_manifold.hpp); 1 - eps^2 is then exact in double precision.
    r.restitution = detail::manifold_exit_speed() / (beta * beta * beta * beta * beta);
    r.dissipated_fraction = 1.0 - r.restitution * r.restitution;
    r.duration = ev.manifold_end_s;
    r.max_overlap = ev.max_overlap;
    r.peak_force = ev.peak_force;
    if (traj) traj->push_back({r.duration, 0.0, -r.restitution, 0.0});
    r.solver.slow_manifold = true;
  } else if (r.ended) {
    const double u5 = Y[U] * Y[U] * Y[U] * Y[U] * Y[U];
    r.dissipated_fraction = 2.0 * Y[W] + (problem.force_end ? u5 : 0.0);
    // Two estimates of eps: the final speed -v, and the energy balance eps^2 = 1 - D
    // (docs/model.md §2.6). D is a quadrature of a positive integrand, accurate in relative terms, so
    // sqrt(1 - D) is the sharper estimate while D is small (its error is D/(2 eps^2) times D's
    // relative error; exact for beta = 0); when eps itself is small only -v can resolve it.
    // Force end at large beta: -v is tiny (beta^-5/3) and only absolutely accurate; at the root
    // the bracket is zero, -v = (5/4) u^2 / beta, where u is accurate in relative terms.
    const double eps_from_speed =
        problem.force_end && beta >= kForceEpsFromOverlapBeta ? 1.25 * Y[U] * Y[U] / beta : -Y[V];
    r.restitution = r.dissipated_fraction < 0.5 ? std::sqrt(1.0 - r.dissipated_fraction) : eps_from_speed;
    r.duration = Y[S];
    r.max_overlap = ev.max_overlap;
    r.peak_force = ev.peak_force;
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
    // similarity engine solves at 1e-12, the tightest rk_table takes): CVODE there.
    const bool explicit_ok = beta < options.erk_below_beta && options.rel_tol >= 1e-12;
    // The explicit pair is rk_table: the same Fehlberg 13(7)8 table as ERKStep, without ARKODE's
    // per-step vector machinery (docs/PERFORMANCE.md, "Side by side").
    if (criterion == EndCriterion::force) {
      if (beta >= options.bdf_from_beta_force) return IntegrationMethod::bdf;
      return explicit_ok ? IntegrationMethod::rk_table : IntegrationMethod::adams;
    }
    // With the slow manifold the creep integrated is only the short relaxation onto it, where
    // ERK was measured faster than BDF (beta = 10, rel-tol 1e-8: fewer steps and less time,
    // docs/PERFORMANCE.md "Figures moved out of code comments"); BDF is for the whole creep, after
    // ERKStep (rk_table has no hand-over to BDF).
    if (beta < options.bdf_from_beta || options.creep_on_slow_manifold) {
      return explicit_ok ? IntegrationMethod::rk_table : IntegrationMethod::adams;
    }
    return explicit_ok ? IntegrationMethod::erk_then_bdf : IntegrationMethod::adams_then_bdf;
  }

  // `max_steps` is the step budget of this attempt (what a failed first attempt left of
  // options.max_steps, for a retry).
  CollisionResult solve(double beta, EndCriterion criterion, std::vector<TrajectorySample>* traj, long max_steps);
  // The rk_table method, from the state solve() has set up in r and `problem`.
  CollisionResult solve_rk_table(CollisionResult r, std::vector<TrajectorySample>* traj, long max_steps,
                                 bool use_manifold);
};

CollisionResult CollisionSolver::Impl::solve(double beta, EndCriterion criterion, std::vector<TrajectorySample>* traj,
                                             long max_steps) {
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

  const IntegrationMethod method = choose(beta, criterion);
  if (method == IntegrationMethod::rk_table) return solve_rk_table(r, traj, max_steps, use_manifold);
  Events ev;
  const bool switch_to_bdf = method == IntegrationMethod::adams_then_bdf || method == IntegrationMethod::erk_then_bdf;
  bool creep_started = false;
  const bool erk_first = method == IntegrationMethod::erk || method == IntegrationMethod::erk_then_bdf;
  Integrator* it = &integrator(method == IntegrationMethod::bdf ? IntegrationMethod::bdf
                               : erk_first                      ? IntegrationMethod::erk
                                                                : IntegrationMethod::adams);
  double* Y = N_VGetArrayPointer(it->y.get());
  Y[U] = 0.0;
  Y[V] = 1.0;
  Y[S] = 0.0;
  Y[W] = 0.0;

  const double rtol = options.rel_tol;
  const double atol = options.abs_tol > 0.0 ? options.abs_tol : rtol * 1e-3;
  auto phase_tolerances_of = [&](Integrator& in, bool bdf) {
    set_tolerances(in, phase_tolerances(N_VGetArrayPointer(in.abstol.get()), beta, criterion, problem, creep_tightening,
                                        rtol, atol, bdf));
  };
  auto start = [&](Integrator& in, double sigma0, bool bdf) {
    reinit(in, sigma0);
    phase_tolerances_of(in, bdf);
    set_max_steps(in, max_steps);
  };
  SolverStats& st = r.solver;
  auto collect = [&](Integrator& in, bool bdf) { add_stats(in, bdf, st); };

  last_error.clear();
  bool on_bdf = method == IntegrationMethod::bdf;
  start(*it, 0.0, on_bdf);
  if (beta >= kLargeBeta || it->erk) {
    set_initial_step(*it, first_step(beta, it->erk ? 1e-2 : 1e-4, N_VGetArrayPointer(it->abstol.get())[W]));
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
  r.termination = Termination::solver_failure;
  // max_steps bounds the whole collision: every CVode call (one per root, restart or trajectory
  // sample) may only take what is left of it.
  auto steps_taken = [&] { return st.steps + steps_of(*it); };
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
      take_roots(found, Y, problem, use_manifold, ev);
      if (ev.ended) {
        r.ended = true;
        r.termination = Termination::ended;
      }
    } else if (flag == CV_TOO_MUCH_WORK) {
      r.termination = Termination::step_limit;
      r.message = "the collision did not end within max_steps = " + std::to_string(options.max_steps) +
                  " integrator steps (at s = " + format_number(Y[S]) + ", overlap " + format_number(Y[U] * Y[U]) + ")";
    } else if (flag < 0) {
      r.termination = Termination::solver_failure;
      r.message = std::string(it->erk ? "ARKODE ERKStep" : "CVODE") +
                  " failed: " + (last_error.empty() ? "flag " + std::to_string(flag) : last_error);
    } else if (sigma >= horizon) {
      r.termination = Termination::horizon;
      r.message = "the collision did not end within the time horizon (sigma = " + format_number(horizon) +
                  ", s = " + format_number(Y[S]) + ")";
    }
    if (traj && flag >= 0) {
      // v = dx/ds: the overlap rate in units of the impact speed.
      traj->push_back({Y[S], Y[U] * Y[U], Y[V], dimensionless_force(Y[U], Y[V], beta)});
    }
    if (r.ended || flag < 0 || (flag != CV_ROOT_RETURN && sigma >= horizon)) break;
    const SolutionScale creep_scale = creep_tightening ? solution_scale(beta, criterion) : SolutionScale{};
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

  assemble_result(r, Y, problem, ev, traj);
  collect(*it, on_bdf);
  st.method = method;
  st.rel_tol = rtol;
  st.abs_tol = atol;
  return r;
}

// rk_table: the embedded pair of detail::fehlberg_13_7_8() stepped over plain arrays. The
// roots are those of the SUNDIALS path (the same functions, directions and hand-overs, through
// take_roots): a sign change over an accepted step is placed on the step's cubic Hermite
// interpolant (Illinois), the step is then taken again with the full method to exactly that
// length (an extremum's value, the maximum overlap or the peak force, is first-order insensitive
// to the place), and at the end root Newton steps on the length of the re-taken step follow, each
// a full-order step, as ERKStep's `land_exactly` does. The error test is ARKODE's (weighted RMS
// norm of the embedded difference against rel_tol |y| + abs_tol at the step's start, accepted
// at <= 1).
CollisionResult CollisionSolver::Impl::solve_rk_table(CollisionResult r, std::vector<TrajectorySample>* traj,
                                                      long max_steps, bool use_manifold) {
  using detail::RkState;
  const detail::RkTable& table = detail::fehlberg_13_7_8();
  const double beta = problem.beta;
  const EndCriterion criterion = r.criterion;
  const auto f = [this](const double* y, double* d) { rhs_values(problem, y, d); };
  const double rtol = options.rel_tol;
  const double atol = options.abs_tol > 0.0 ? options.abs_tol : rtol * 1e-3;
  double A[kStates];
  double phase_rtol = phase_tolerances(A, beta, criterion, problem, creep_tightening, rtol * kRkTableTighterBy,
                                       atol * kRkTableTighterBy, false);
  SolverStats& st = r.solver;
  // The step-size controller: h_new = h * 0.9 err^(-1/(p+1)) within [0.2, 10], p the embedding's
  // order (Hairer, Norsett & Wanner, Solving ODEs I, II.4).
  const double exponent = 1.0 / (table.embedding_order + 1);
  const double horizon = sigma_horizon(beta);

  RkState y{0.0, 1.0, 0.0, 0.0}, k0{}, y1{}, k1{}, err{};
  f(y.data(), k0.data());
  st.rhs_evals = 1;
  double sigma = 0.0;
  double h = first_step(beta, 1e-2, A[W]);
  double g0[kRoots], g1[kRoots], gt[kRoots];
  root_values(problem, y.data(), g0);
  st.root_evals = 1;
  Events ev;
  bool rejected = false;
  if (traj) {
    traj->clear();
    traj->push_back({0.0, 0.0, 1.0, 0.0});
  }
  r.termination = Termination::solver_failure;
  auto take_step = [&](double length) {
    detail::rk_table_step(table, f, y, k0, length, y1, err);
    st.rhs_evals += table.stages - 1;
  };
  auto error_norm = [&] {
    double sum = 0.0;
    for (int n = 0; n < kStates; ++n) {
      const double w = err[n] / (phase_rtol * std::fabs(y[n]) + A[n]);
      sum += w * w;
    }
    return std::sqrt(sum / kStates);
  };
  // The first theta in (0, 1] past the sign change of root i on the Hermite interpolant.
  auto place_root = [&](int i, double length) {
    if (g1[i] == 0.0) return 1.0;
    double a = 0.0, ga = g0[i], b = 1.0, gb = g1[i];
    int side = 0;
    for (int k = 0; k < 100 && b - a > 1e-15; ++k) {
      double t = (a * gb - b * ga) / (gb - ga);
      if (!(t > a && t < b)) t = 0.5 * (a + b);
      const RkState yt = detail::hermite(y, k0, y1, k1, length, t);
      root_values(problem, yt.data(), gt);
      ++st.root_evals;
      if (gt[i] <= 0.0) {
        b = t;
        gb = gt[i];
        if (side == -1) ga *= 0.5;
        side = -1;
      } else {
        a = t;
        ga = gt[i];
        if (side == 1) gb *= 0.5;
        side = 1;
      }
    }
    return b;
  };
  for (;;) {
    if (st.steps >= max_steps) {
      r.termination = Termination::step_limit;
      r.message = "the collision did not end within max_steps = " + std::to_string(options.max_steps) +
                  " integrator steps (at s = " + format_number(y[S]) + ", overlap " + format_number(y[U] * y[U]) + ")";
      break;
    }
    if (sigma >= horizon) {
      r.termination = Termination::horizon;
      r.message = "the collision did not end within the time horizon (sigma = " + format_number(horizon) +
                  ", s = " + format_number(y[S]) + ")";
      break;
    }
    const double length = std::min(h, horizon - sigma);
    take_step(length);
    const double e = error_norm();
    if (!(e <= 1.0)) {
      ++st.error_test_failures;
      rejected = true;
      h = length * (std::isfinite(e) ? std::max(0.2, 0.9 * std::pow(e, -exponent)) : 0.25);
      if (!(h > 1e-14 * sigma) || st.error_test_failures > max_steps) {
        r.termination = Termination::solver_failure;
        r.message = "the rk_table integrator (Fehlberg 13(7)8) could not meet its error test: step " +
                    format_number(h) + " in sigma at s = " + format_number(y[S]) + ", overlap " +
                    format_number(y[U] * y[U]);
        break;
      }
      continue;
    }
    ++st.steps;
    f(y1.data(), k1.data());
    ++st.rhs_evals;
    root_values(problem, y1.data(), g1);
    ++st.root_evals;
    // No growth right after a rejected step.
    const double next_h =
        length * std::clamp(0.9 * std::pow(std::max(e, 1e-30), -exponent), 0.2, rejected ? 1.0 : 10.0);
    rejected = false;

    bool crossed[kRoots] = {false, false, false, false, false};
    int first = -1;
    double theta = 1.0;
    for (int i = 0; i < kRoots; ++i) {
      if (!(g0[i] > 0.0 && g1[i] <= 0.0)) continue;
      crossed[i] = true;
      const double t = place_root(i, length);
      if (first < 0 || t < theta) {
        first = i;
        theta = t;
      }
    }
    int found[kRoots] = {0, 0, 0, 0, 0};
    bool landed = true;
    double advanced = length;
    if (first >= 0) {
      // Root 3 alone, the creep start, is only landed on where a value is taken or the
      // tolerances change (as on the SUNDIALS path).
      const RkState at_root = detail::hermite(y, k0, y1, k1, length, theta);
      const SolutionScale cs = creep_tightening ? solution_scale(beta, criterion) : SolutionScale{};
      const bool tolerances_change = cs.u != 1.0 || cs.v != 1.0;
      const bool only_creep_start = first == 3 && !crossed[0] && !crossed[1] && !crossed[2] && !crossed[4];
      if (only_creep_start && !tolerances_change &&
          !(use_manifold && manifold_y(at_root[U], beta) >= detail::kManifoldMinY)) {
        found[3] = 1;
        take_roots(found, at_root.data(), problem, use_manifold, ev);
        landed = false;
      } else {
        advanced = theta * length;
        take_step(advanced);
        ++st.steps;
        root_values(problem, y1.data(), gt);
        for (int i = 0; i < kRoots; ++i) found[i] = i == first || (crossed[i] && gt[i] <= 0.0);
        if (found[0]) {
          for (int k = 0; k < 4; ++k) {
            const double dstep = -end_function(y1.data(), problem) / end_function_rate(y1.data(), problem);
            if (!(std::fabs(dstep) > 1e-15 * (sigma + advanced))) break;
            advanced = std::clamp(advanced + dstep, 0.0, length);
            take_step(advanced);
            ++st.steps;
          }
        }
      }
    } else {
      landed = false;
    }
    sigma += advanced;
    y = y1;
    if (landed) {
      f(y.data(), k0.data());
      ++st.rhs_evals;
      take_roots(found, y.data(), problem, use_manifold, ev);
    } else {
      k0 = k1;
    }
    if (traj) traj->push_back({y[S], y[U] * y[U], y[V], dimensionless_force(y[U], y[V], beta)});
    if (ev.ended) {
      r.ended = true;
      r.termination = Termination::ended;
      break;
    }
    if (found[3]) {
      phase_rtol = phase_tolerances(A, beta, criterion, problem, creep_tightening, rtol * kRkTableTighterBy,
                                    atol * kRkTableTighterBy, false);
    }
    root_values(problem, y.data(), g0);
    h = next_h;
  }
  assemble_result(r, y.data(), problem, ev, traj);
  st.method = IntegrationMethod::rk_table;
  st.rel_tol = rtol;
  st.abs_tol = atol;
  return r;
}

CollisionSolver::CollisionSolver(CollisionOptions options) : impl_(std::make_unique<Impl>(options)) {}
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

CollisionResult CollisionSolver::solve(double beta, EndCriterion criterion, std::vector<TrajectorySample>* trajectory) {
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
  if (r.ended &&
      !(std::isfinite(r.duration) && r.duration > 0.0 && std::isfinite(r.max_overlap) && r.max_overlap > 0.0 &&
        std::isfinite(r.peak_force) && r.peak_force > 0.0 && std::isfinite(r.restitution))) {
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
