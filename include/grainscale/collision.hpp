// grainscale/collision.hpp — the two-body viscoelastic Hertz collision (docs/model.md §2, §6).
//
// Everything about one collision is a function of the dimensionless damping beta alone
// (Pöschel et al. 2001, Eqs. 6-7):  x'' + (5/4) x^(3/2) + beta sqrt(x) x' = 0, x(0) = 0, x'(0) = 1.
// The solver integrates that equation with SUNDIALS CVODE and reports restitution, duration,
// maximum overlap, peak force and the dissipated energy fraction; `collide()` converts to SI.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "grainscale/contact.hpp"

namespace grainscale {

/// When a collision ends.
enum class EndCriterion {
  overlap,  ///< the overlap returns to zero (Pöschel et al. 2001)
  force,    ///< the contact force returns to zero (Schwager & Pöschel, PRE 78, 051304 (2008))
};

enum class IntegrationMethod {
  adams,           ///< CVODE Adams-Moulton with fixed-point iteration: cheap for small beta
  bdf,             ///< CVODE BDF with Newton iteration and an analytic dense Jacobian: stiff, large beta
  adams_then_bdf,  ///< Adams up to the overlap end's creeping phase, BDF in it
  erk,             ///< ARKODE ERKStep, Fehlberg 13(7)8 explicit Runge-Kutta: fastest while not stiff
  erk_then_bdf,    ///< ERKStep up to the overlap end's creeping phase, CVODE BDF in it
  automatic,       ///< by regime (CollisionOptions): rk_table below `erk_below_beta` (rel_tol >= 1e-12),
                   ///< Adams above; the overlap end's whole creep (manifold off) by ERK/Adams then BDF
                   ///< from `bdf_from_beta`
  rk_table,        ///< the Fehlberg 13(7)8 table SUNDIALS ships (ARKODE_FEHLBERG_13_7_8), stepped in plain
                   ///< C++ over the four states with ERKStep's roots and hand-overs: fastest while not stiff
};

enum class Termination {
  ended,           ///< the end criterion was met; every result field is valid
  step_limit,      ///< `max_steps` integrator steps were taken before the collision ended
  horizon,         ///< the (beta-dependent) time horizon was reached before the collision ended
  solver_failure,  ///< CVODE gave up (error-test or convergence failures); see `message`
};

const char* to_string(EndCriterion criterion);

/// The one default end criterion of every verb and option struct (docs/collision.md, "End of the collision"):
/// the bodies separate when the contact force returns to zero, as in a real impact (Schwager &
/// Pöschel 2008); the overlap end adds a phase in which the bodies would pull on each other.
inline constexpr EndCriterion kDefaultEndCriterion = EndCriterion::force;
const char* to_string(IntegrationMethod method);
const char* to_string(Termination termination);

struct CollisionOptions {
  /// Relative tolerance of CVODE, in (1e-14, 1e-2]. The default keeps restitution within 1e-9
  /// (absolute) and duration within 1e-9 (relative) of the high-precision reference.
  double rel_tol = 1e-11;
  /// Absolute tolerance on the dimensionless states, in (0, 1e-2]; 0 selects rel_tol * 1e-3.
  double abs_tol = 0.0;
  IntegrationMethod method = IntegrationMethod::automatic;
  /// For `automatic` with `creep_on_slow_manifold` off: beta at and above which the overlap
  /// end's creeping phase is left to BDF, > 0. Measured crossover: docs/PERFORMANCE.md.
  double bdf_from_beta = 8.0;
  /// For `automatic`: beta from which the force end uses BDF, > 0. Measured slower than Adams
  /// at every beta (docs/PERFORMANCE.md), so by default never.
  double bdf_from_beta_force = 1e300;
  /// For `automatic`: the explicit pair (rk_table) below this beta, > 0; above, Adams: at large beta the approach to
  /// the turning point is an exponential decay over ~(5/3) ln(beta) relaxation times, which holds an explicit method to
  /// stability-limited steps; at loose tolerances its solution can then stay on one side of the force-bracket root and
  /// miss the end (beta >= 1e3 at rel-tol 1e-4, 3e3 at 1e-6; measured over rel-tol 1e-13 .. 1e-4), and from 1e6 it runs
  /// into max_steps.
  double erk_below_beta = 300.0;
  /// Overlap end: once the creeping phase has settled on its slow manifold (beta >~ 10), end the
  /// collision from the manifold's expansion instead of integrating the creep (docs/collision.md,
  /// "Large beta"). false: integrate to the end (slow, and it fails at beta >~ 1e5).
  bool creep_on_slow_manifold = true;
  /// Upper bound on integrator steps per collision, >= 10.
  long max_steps = 200000;

  /// Throws InputError naming the field, its value and the allowed range.
  void validate() const;
};

struct SolverStats {
  long steps = 0;
  long rhs_evals = 0;
  long jacobian_evals = 0;
  long error_test_failures = 0;
  long nonlinear_iterations = 0;
  long nonlinear_failures = 0;
  long root_evals = 0;
  IntegrationMethod method = IntegrationMethod::adams;  ///< the method actually used
  /// The creeping phase was not integrated: the end was taken from the slow manifold.
  bool slow_manifold = false;
  double rel_tol = 0.0;
  double abs_tol = 0.0;
};

/// Outcome of one dimensionless collision. Times in units of tau0, overlaps in units of xi0,
/// forces in units of m_eff g^2 / xi0. The physical fields are valid only when `ended`.
struct CollisionResult {
  EndCriterion criterion = EndCriterion::overlap;
  double beta = 0.0;
  bool ended = false;
  Termination termination = Termination::solver_failure;
  std::string message;  ///< why it did not end; empty when it ended

  double restitution = 0.0;          ///< -x'(s_end)
  double dissipated_fraction = 0.0;  ///< 1 - eps^2, integrated (exact in relative terms for tiny beta)
  double duration = 0.0;             ///< s_end
  double max_overlap = 0.0;          ///< max x
  double peak_force = 0.0;           ///< max of (5/4) x^(3/2) + beta sqrt(x) x'
  SolverStats solver;
};

/// One sample of a collision trajectory (dimensionless).
struct TrajectorySample {
  double time = 0.0;
  double overlap = 0.0;
  double overlap_rate = 0.0;
  double force = 0.0;
};

/// Reusable solver: keeps its CVODE memory between solves, so repeated solves (matching,
/// calibration, benchmarks) do not pay for allocation. Not thread-safe; one per thread.
class CollisionSolver {
 public:
  explicit CollisionSolver(CollisionOptions options = {});
  ~CollisionSolver();
  CollisionSolver(CollisionSolver&&) noexcept;
  CollisionSolver& operator=(CollisionSolver&&) noexcept;
  CollisionSolver(const CollisionSolver&) = delete;
  CollisionSolver& operator=(const CollisionSolver&) = delete;

  const CollisionOptions& options() const;

  /// beta must be finite and >= 0 (InputError otherwise). With `trajectory`, every integrator
  /// step is recorded (slower). A result whose values leave double precision (beta far beyond
  /// 1e10) is a solver_failure with a message, never "ended" with inf or 0 in it.
  CollisionResult solve(double beta, EndCriterion criterion, std::vector<TrajectorySample>* trajectory = nullptr);

 private:
  CollisionResult solve_once(double beta, EndCriterion criterion, std::vector<TrajectorySample>* trajectory);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A collision in SI units.
struct PhysicalCollision {
  CollisionScales scales;
  CollisionResult result;  ///< dimensionless
  double duration_s = 0.0;
  double max_overlap_m = 0.0;
  double peak_force_n = 0.0;
};

/// Solves the collision of a contact pair (whose damping must be known) at the impact speed.
PhysicalCollision collide(const ContactPair& pair, double impact_speed_m_s, EndCriterion criterion,
                          CollisionSolver& solver);

}  // namespace grainscale
