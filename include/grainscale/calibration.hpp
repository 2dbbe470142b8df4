// grainscale/calibration.hpp — damping calibration: the viscoelastic dissipative constant A [s]
// fitted to measured coefficients of restitution (docs/calibration.md).
//
// A is rarely tabulated; labs measure restitution e at a few impact speeds g. For a contact pair
// every collision is a function of beta = b A g^(1/5) alone, b = (3/2)(5/4)^(3/5)(kappa/m_eff)^(2/5)
// (Eq. 7, docs/model.md §2.5), so the model of measurement i is eps(b A g_i^(1/5)) and the fit is 1-D:
//
//   chi^2(A) = sum_i ((e_i - eps(beta_i(A))) / sigma_i)^2,   minimised over theta = ln A in bounds.
//
//   grainscale::DampingFitResult fit = grainscale::fit_damping(
//       grainscale::Body::sphere(steel, 0.01), grainscale::Body::sphere(steel, 0.01),
//       grainscale::read_restitution_csv("drops.csv"));
//   // fit.damping_s, fit.damping_uncertainty_s, fit.points[i].residual, ...
//
// Uncertainty rule (the same as scipy's curve_fit with absolute_sigma = true / false):
//   sigma_theta^2 = s^2 / sum_i J_i^2,  J_i = d((e_i - eps_i)/sigma_i)/d theta   (linearised covariance,
//   i.e. the inverse of half the Gauss-Newton curvature of chi^2 at the optimum), with
//   s^2 = 1               when every measurement has its uncertainty (the sigmas are taken as true), and
//   s^2 = chi^2 / (N - 1) when none has one (sigma_i = 1: the scatter of the residuals sets the scale).
//   damping_uncertainty_s = A sigma_theta (first order; the 1-sigma interval in A is A exp(+-sigma_theta)).
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "grainscale/collision.hpp"
#include "grainscale/contact.hpp"
#include "grainscale/master_curve.hpp"
#include "grainscale/material.hpp"
#include "grainscale/measurements.hpp"

namespace grainscale {

/// One measured coefficient of restitution.
struct RestitutionMeasurement {
  double impact_speed_m_s = 0.0;      ///< relative normal impact speed g, finite and > 0
  double restitution = 0.0;           ///< measured e, in (0, 1]
  std::optional<double> uncertainty;  ///< one-sigma uncertainty of e, finite and > 0
  std::string label;                  ///< where it came from ("drops.csv row 3 (line 5)"); may be empty

  /// Throws InputError "<label>: <field> = <value> is out of range: ..." for the first bad field.
  void validate() const;
};

/// The most measurements a restitution CSV may hold: a fit of 1e6 rows took 23 s; 1e5 take
/// about 2 s (docs/ROBUSTNESS.md, Limits).
inline constexpr std::size_t kMaxRestitutionRows = 100000;

/// Measurements from CSV text: a header with the columns `impact_speed_m_s` and `restitution`
/// and optionally `uncertainty` (names ignore ASCII case and surrounding spaces; any order; no
/// other columns), then one row per measurement. RFC 4180 quoting; LF or CRLF; a UTF-8 BOM is
/// skipped; blank lines and lines whose first non-blank character is '#' (outside a quoted field)
/// are ignored. When the `uncertainty` column is present every row needs a value. Errors are
/// InputError "<file_label> row N (line L): <column> = <value> ..." (rows count data rows from 1).
/// An empty result is not an error here; fit_damping() needs at least 2 rows. More than
/// kMaxRestitutionRows rows are an InputError.
std::vector<RestitutionMeasurement> parse_restitution_csv(const std::string& text, const std::string& file_label);
/// Reads the file and parses it (labels name the path). InputError when it cannot be read.
std::vector<RestitutionMeasurement> read_restitution_csv(const std::string& path);

struct DampingFitOptions {
  /// End of a collision. `force` by default: a lab measures bodies that separate when the contact
  /// force vanishes (they cannot pull on each other), which is the force criterion (Schwager &
  /// Pöschel 2008); the overlap criterion would include an unphysical attractive phase.
  EndCriterion criterion = EndCriterion::force;
  /// How eps(beta) is computed. The default (automatic, 1e-10) uses the master curve wherever it
  /// covers beta (relative error <= 1e-10, far below any measured scatter and below the 1e-6
  /// recovery the tests require) and CVODE at rel_tol 1e-12 beyond it.
  RestitutionModel model{RestitutionModel::Source::automatic, 1e-10};
  /// Search bounds on A [s]; both finite, > 0 and min < max when given. Defaults (from the data):
  /// lower, the A at which the largest beta is `default_min_beta` (every eps within ~1e-9 of 1);
  /// upper, the A at which the largest beta is just below master_curve_beta_max() (1e4; eps ~ 1e-19 for the
  /// overlap end).
  std::optional<double> min_damping_s;
  std::optional<double> max_damping_s;
  /// Convergence: absolute tolerance on theta = ln A, in [1e-14, 1e-2] (1e-10: A to 1e-10 relative).
  double log_damping_tol = 1e-10;
  /// Most chi^2 evaluations of the local refinement, >= 10 (the scan before it is not counted).
  int max_evaluations = 500;

  static constexpr double default_min_beta = 1e-9;

  /// Throws InputError naming the field, its value and the allowed range.
  void validate() const;
};

enum class DampingFitStatus {
  converged,       ///< the minimum lies inside the bounds and ln A is within log_damping_tol
  at_lower_bound,  ///< chi^2 is smallest at the lower bound: the data are (nearly) elastic; A is an upper limit at best
  at_upper_bound,  ///< chi^2 is smallest at the upper bound: the data are more damped than the bounds allow
  evaluation_limit,  ///< max_evaluations was reached; A is the best value found
};
const char* to_string(DampingFitStatus status);

/// One measurement with the fitted model at the optimum.
struct DampingFitPoint {
  RestitutionMeasurement measurement;
  double fitted_restitution = 0.0;   ///< eps(beta_i) at the fitted A
  double residual = 0.0;             ///< e_i - eps_i
  double normalized_residual = 0.0;  ///< residual / sigma_i (sigma_i = 1 without uncertainties)
  double beta = 0.0;                 ///< beta_i at the fitted A
  double duration_s = 0.0;           ///< collision duration at the fitted A
};

struct DampingFitResult {
  DampingFitStatus status = DampingFitStatus::converged;
  std::string message;                   ///< what the status means for this fit; empty when converged
  double damping_s = 0.0;                ///< fitted A
  double damping_uncertainty_s = 0.0;    ///< A sigma_theta (see the rule at the top of this header)
  double log_damping_uncertainty = 0.0;  ///< sigma_theta, the 1-sigma uncertainty of ln A
  double chi2 = 0.0;                     ///< sum of normalized_residual^2 at the optimum
  int dof = 0;                           ///< N - 1
  double reduced_chi2 = 0.0;             ///< chi2 / dof
  bool weighted = false;                 ///< every measurement had an uncertainty
  std::string uncertainty_rule;          ///< the rule applied, in words
  EndCriterion criterion = EndCriterion::force;
  std::string restitution_source;  ///< "master_curve", "solver" or "master_curve+solver"
  double min_damping_s = 0.0;      ///< the search bounds actually used
  double max_damping_s = 0.0;
  int evaluations = 0;                  ///< chi^2 evaluations (scan + refinement + uncertainty)
  long collision_evaluations = 0;       ///< eps(beta) evaluations in all
  std::vector<DampingFitPoint> points;  ///< in input order
  std::vector<std::string> warnings;    ///< model validity (docs/model.md §2.9), fit quality
};

/// Fits the pair's A to `data` (the bodies' own damping is ignored). At most one body may be a
/// wall. Throws InputError for invalid bodies, options or measurements (fewer than 2, a bad
/// value), SolverError when eps cannot be computed at the optimum.
DampingFitResult fit_damping(const Body& a, const Body& b, const std::vector<RestitutionMeasurement>& data,
                             const DampingFitOptions& options = {});

/// The measurement error assumed for a restitution record that states none (one sigma of e):
/// the typical scatter of drop and pendulum tests (docs/calibration.md).
inline constexpr double kDefaultRestitutionSigma = 0.02;
/// A fit with reduced chi^2 above this says the data do not follow the viscoelastic law
/// (damping_flag "inconsistent": plastic or adhesive regimes, 1 - e not growing like g^(1/5)).
inline constexpr double kInconsistentReducedChi2 = 4.0;

/// A damping constant fitted to a material's restitution records (materials_db/damping_fits.csv).
struct MaterialDampingFit {
  std::string material;
  DampingFitResult fit;          ///< A, its uncertainty, chi^2, the points
  std::string flag;              ///< "", "single_point" or "inconsistent" (Material::damping_flag)
  std::size_t measurements = 0;  ///< records used
  std::string source;            ///< the fit and its data, for damping_source
};

/// Fits A of `material` to its fittable records (impact speed and radius known): spheres on an
/// equal sphere, or on a wall of a material `find` knows (the pair's A is attributed to the
/// sphere's material). The records are grouped by counterpart and radius; the largest group is
/// fitted (ties: the first). A record without an uncertainty gets kDefaultRestitutionSigma. One
/// record alone gives A exactly, its uncertainty propagated from the record's sigma (flag
/// "single_point"). Empty when no record is fittable. Force end (kDefaultEndCriterion).
std::optional<MaterialDampingFit> fit_material_damping(
    const Material& material, const std::vector<RestitutionRecord>& records,
    const std::function<std::optional<Material>(const std::string&)>& find);

}  // namespace grainscale
