// grainscale/master_curve.hpp — restitution, duration and maximum overlap as universal functions
// of beta (docs/model.md §2.5), per end criterion, evaluated from a precomputed table instead
// of a CVODE solve, hundreds to thousands of times faster (figures: docs/PERFORMANCE.md).
//
// How the table is made. At build time, `grainscale_master_curve_generator` (src/) solves the
// dimensionless collision at Chebyshev nodes with a high-precision CVODE formulation of its own
// (src/collision_reference.hpp: pure relative tolerance 1.1e-14; the force bracket integrated as
// a state, which makes the force-end time well conditioned at large beta) and writes the
// Chebyshev coefficients as C++ source that is compiled into the library.
// Why build time and not lazily at first use: the table costs ~500 solves (2-4 s on one core),
// which a first call from the CLI or a test must not pay; a build-time table is also the same
// bits in every process, so the error bound checked by the tests is the bound of what ships,
// and nothing is shared between threads at run time. Generation runs once per build tree.
//
// Layout. sqrt(beta) in [0, 0.5] is one piece: the overlap end is analytic in beta, but the force
// end has terms in beta^(5/2) (the elastic energy left at separation), which are analytic in
// sqrt(beta); restitution is stored as -ln(eps)/beta = 1.008910... at beta -> 0, so 1 - eps and
// 1 - eps^2 keep their relative accuracy for tiny beta. From beta = 0.25 to 1e4, pieces in
// t = ln(beta), bisected at build time until the last Chebyshev coefficients are below 2e-12,
// hold ln(eps), ln(s_end), ln(x_max) (for the overlap end eps falls like 10.07 beta^-5, 19
// decades over the table). 24 nodes per piece and function.
//
// Error bound. kMasterCurveRelativeErrorBound = 1e-10 (relative, for restitution, dissipated
// fraction, duration and maximum overlap, both criteria, beta in [0, 1e4]) is checked by
// tests/test_master_curve.cpp (a) at the points where the interpolation error of every piece
// peaks — the Chebyshev extrema, which lie between the nodes, and the piece ends — against direct
// reference solves (measured maximum 1.2e-12), (b) against the independent 30-digit table
// tests/data/collision_reference.csv (measured maximum 8.4e-12, beta from 0 to 1e4), and (c)
// against CollisionSolver, a second formulation. The generator's Chebyshev tail estimate is
// below 7.5e-13 in every piece. Figures: docs/PERFORMANCE.md, "Work-precision study".
// Beyond beta = 1e4: the overlap end's restitution follows eps = C beta^-5 exactly up to
// exponentially small terms (the equation is invariant under x -> beta^-4 X, s -> beta T, and the
// exit speed of the rescaled problem no longer depends on its huge initial speed); eps beta^5 is
// the same to 2e-12 at beta = 10, 100, 1e3, 1e4, so `master_curve_restitution` extends the overlap
// curve with that law. Everything else beyond the table is for the solver (see RestitutionModel).
#pragma once

#include <memory>
#include <string>

#include "grainscale/collision.hpp"

namespace grainscale {

/// Upper end of the master curve table (dimensionless beta); the table starts at beta = 0.
double master_curve_beta_max();

/// Proven relative error bound of every master curve value inside [0, master_curve_beta_max()]
/// (restitution, dissipated fraction, duration, maximum overlap; both criteria).
constexpr double kMasterCurveRelativeErrorBound = 1e-10;

/// The collision as the master curve sees it (dimensionless, like CollisionResult).
struct MasterCurvePoint {
  double restitution = 0.0;
  double dissipated_fraction = 0.0;  ///< 1 - eps^2, relative accuracy kept for tiny beta
  double duration = 0.0;             ///< s_end, in units of tau0
  double max_overlap = 0.0;          ///< x_max, in units of xi0
};

/// True when beta lies in [0, master_curve_beta_max()].
bool master_curve_covers(double beta);

/// All values at beta. Throws InputError unless 0 <= beta <= master_curve_beta_max().
MasterCurvePoint master_curve(double beta, EndCriterion criterion);

/// Restitution only (faster). For the overlap end beyond the table, the asymptotic law
/// eps = C beta^-5 (same bound); throws InputError for beta < 0, NaN, or the force end beyond the
/// table.
double master_curve_restitution(double beta, EndCriterion criterion);

/// How a consumer (matcher, plan, calibration) wants its restitution computed.
struct RestitutionModel {
  enum class Source {
    master_curve,  ///< always the table (InputError outside its range)
    solver,        ///< always a CVODE solve, at a rel_tol derived from required_accuracy
    automatic,     ///< the table when it covers beta and its bound meets required_accuracy
  };
  Source source = Source::automatic;
  /// Relative accuracy the consumer needs in restitution and duration, in [1e-10, 1e-2].
  double required_accuracy = 1e-6;

  /// Throws InputError naming the field, its value and the allowed range.
  void validate() const;
};

const char* to_string(RestitutionModel::Source source);

/// One evaluation with its provenance.
struct CollisionEstimate {
  MasterCurvePoint values;
  RestitutionModel::Source source = RestitutionModel::Source::master_curve;  ///< what was used
  bool ended = true;  ///< false only when the solver could not finish (see message)
  std::string message;
  double rel_tol = 0.0;  ///< CVODE rel_tol when the solver was used, 0 otherwise
};

/// Evaluates collisions per a RestitutionModel; owns the CVODE solver it needs (created on first
/// use). Not thread-safe; one per thread.
class CollisionEvaluator {
 public:
  explicit CollisionEvaluator(RestitutionModel model = {});
  ~CollisionEvaluator();
  CollisionEvaluator(CollisionEvaluator&&) noexcept;
  CollisionEvaluator& operator=(CollisionEvaluator&&) noexcept;

  const RestitutionModel& model() const { return model_; }
  /// The CVODE rel_tol used for a required accuracy (calibrated by the work-precision study).
  static double solver_rel_tol(double required_accuracy);

  CollisionEstimate evaluate(double beta, EndCriterion criterion);

 private:
  RestitutionModel model_;
  std::unique_ptr<CollisionSolver> solver_;
};

}  // namespace grainscale
