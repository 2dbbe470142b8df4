// grainscale/accuracy.hpp — what accuracy costs in time: the work-precision study behind
// `grainscale accuracy` and docs/PERFORMANCE.md. For each method (CVODE Adams, CVODE BDF, the
// automatic choice, ARKODE ERK, the master curve, DEM-style velocity Verlet) and each setting (rel_tol or
// steps per collision), the achieved relative error in restitution and duration against an
// independent reference, and the median CPU time per evaluation.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "grainscale/collision.hpp"

namespace grainscale {

struct WorkPrecisionOptions {
  /// Dimensionless damping values to evaluate; each finite, in [0, 1e3]; at least one.
  std::vector<double> betas = {1e-3, 1e-2, 0.1, 1.0, 10.0};
  EndCriterion criterion = kDefaultEndCriterion;
  /// CVODE relative tolerances, each in [1e-13, 1e-2].
  std::vector<double> rel_tols = {1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12};
  /// Verlet steps per collision, each in [2, 1e6].
  std::vector<long> verlet_steps = {10, 20, 50, 100, 200, 500, 1000, 2000, 5000, 10000};
  /// CPU time spent timing one (method, setting, beta), in seconds, in [0, 10]; the median of
  /// the repeats is reported (at least 3 repeats).
  double timing_budget_s = 0.02;
  /// Also compare the reference with this high-precision table (CSV: beta, criterion,
  /// restitution, dissipated_fraction, duration, ...); empty: no table.
  std::string reference_table_csv;

  /// Throws InputError naming the field, its value and the allowed range.
  void validate() const;
};

/// Result of one method at one setting for one beta.
struct WorkPrecisionSample {
  double beta = 0.0;
  bool ended = false;
  double restitution_error = 0.0;  ///< |eps - eps_ref| / eps_ref
  double duration_error = 0.0;     ///< |s - s_ref| / s_ref
  double time_us = 0.0;            ///< median CPU time (thread) per evaluation
  long steps = 0;
  long rhs_evals = 0;  ///< right-hand-side (force) evaluations
};

/// One point of the work-precision diagram: a method at a setting, over all betas.
struct WorkPrecisionPoint {
  std::string method;   ///< cvode_adams, cvode_bdf, cvode_automatic, arkode_erk, master_curve, verlet
  std::string setting;  ///< "rel_tol", "steps_per_collision" or "none"
  double setting_value = 0.0;
  bool all_ended = true;
  double max_restitution_error = 0.0;  ///< over the betas that ended
  double max_duration_error = 0.0;
  double mean_time_us = 0.0;  ///< mean over betas of the per-beta median
  double mean_steps = 0.0;
  double mean_rhs_evals = 0.0;
  std::vector<WorkPrecisionSample> samples;
};

struct WorkPrecisionReference {
  std::string description;
  std::vector<double> restitution, duration;  ///< per beta
  /// Largest relative difference of the reference from the cross-checks, per beta set.
  std::string cross_check;
  double cross_check_restitution = 0.0;
  double cross_check_duration = 0.0;
  /// Comparison with the high-precision table, when one was given and had matching rows.
  int table_rows_matched = 0;
  double table_restitution = 0.0;
  double table_duration = 0.0;
};

struct WorkPrecisionStudy {
  WorkPrecisionOptions options;
  WorkPrecisionReference reference;
  std::vector<WorkPrecisionPoint> points;
  double wall_time_s = 0.0;
};

/// One row of a high-precision reference table.
struct ReferenceTableRow {
  double beta = 0.0, restitution = 0.0, duration = 0.0;
};

/// The rows of `criterion` in a reference CSV (header, then beta, criterion, restitution,
/// dissipated_fraction, duration, ...: tests/data/collision_reference.csv). Throws InputError
/// when the file cannot be read or a row is malformed.
std::vector<ReferenceTableRow> read_reference_table(const std::string& path, EndCriterion criterion);

/// Runs the study. `progress` (may be empty) receives one line per method and setting.
WorkPrecisionStudy run_work_precision(const WorkPrecisionOptions& options,
                                      const std::function<void(const std::string&)>& progress = {});

}  // namespace grainscale
