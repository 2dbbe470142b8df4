// grainscale/plan.hpp — the experiment plan (docs/model.md §4.2): the substitute search (matcher.hpp)
// plus everything a lab needs to run the scaled experiment: alpha, lambda, n; every scaled length
// and observation time; the recommended material and the runners-up with their mismatches and
// the provenance of every number; lab impact speeds, collision durations and the camera frame
// rate that resolves a collision; the naive-scaling prediction (similarity.hpp); validity
// warnings; whether the damping could be checked.
//
// Without a scene the plan uses an embedded default (default_plan_scene_json(), compiled from
// examples/paper_example_plan.json): the paper's steel example, R = 10 cm, L = 10 m, alpha = 0.1,
// A = 2e-5 s (inline, as in the paper's Table I), impact speeds 0.05-2 m/s, observation at 100 s.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "grainscale/matcher.hpp"
#include "grainscale/material_database.hpp"
#include "grainscale/scene.hpp"
#include "grainscale/similarity.hpp"

namespace grainscale {

/// The embedded default scene (JSON text).
const std::string& default_plan_scene_json();

struct PlanOptions {
  MatchOptions match;
  /// How many candidates the plan lists (the recommended one included), in [1, 1000].
  std::size_t top = 5;
  /// Camera rule: at least this many frames per (shortest) lab collision, in [1, 1000].
  int frames_per_collision = 10;
  /// Lab impact speeds listed (geometric in the scene's range), in [1, 100].
  int lab_speed_samples = 3;
  /// Without the cohesion_jkr effect, lab impact speeds below this get a warning: very slow
  /// impacts are dominated by adhesion, which the model lacks (docs/model.md §2.9). A heuristic
  /// default (sticking speeds of mm-size grains are of order mm/s to cm/s), > 0.
  double adhesion_warning_speed_m_s = 0.01;
  void validate() const;
};

/// One lab collision of the recommended material (particle-particle).
struct LabCollision {
  double impact_speed_m_s = 0.0;      ///< original g
  double lab_impact_speed_m_s = 0.0;  ///< g' = (alpha / lambda) g
  double original_duration_s = 0.0;
  double lab_duration_s = 0.0;
  double original_restitution = 1.0;
  double lab_restitution = 1.0;
};

/// A database row for the Ashby chart.
struct DatabasePoint {
  std::string name;
  std::string category;
  double density_kg_m3 = 0.0;
  double plane_strain_modulus_pa = 0.0;  ///< Y / (1 - nu^2)
};

/// One dimensionless group the recommended substitute does not hold exactly (docs/report.md,
/// "mismatch budget"): its original and lab values, lab / original - 1, and what to do.
struct MismatchEntry {
  std::string group;
  std::optional<double> original;        ///< empty when unknown
  std::optional<double> lab;             ///< empty when unknown
  std::optional<double> relative_error;  ///< lab / original - 1; empty when either is unknown
  std::string advice;
};

/// Where the model stops, for the original system and the recommended lab one (docs/limits.md).
/// Each value is empty when the scene or the data do not allow it.
struct PlanLimits {
  std::optional<double> original_max_impact_speed_m_s, lab_max_impact_speed_m_s;
  std::optional<double> original_yield_speed_m_s, lab_yield_speed_m_s;        ///< first yield (von Mises)
  std::optional<double> original_settling_speed_m_s, lab_settling_speed_m_s;  ///< Schiller-Naumann
  std::optional<double> original_settling_reynolds, lab_settling_reynolds;
  std::optional<double> original_stokes_number, lab_stokes_number;            ///< at the highest impact speed
  std::optional<double> original_sticking_speed_m_s, lab_sticking_speed_m_s;  ///< JKR
  std::optional<double> original_bond_number, lab_bond_number;                ///< JKR pull-off / weight
  std::optional<double> coriolis_ratio;     ///< 2 Omega v' / (n G) at the highest lab speed
  std::optional<double> gravity_variation;  ///< model height / arm radius
  std::optional<double> particle_mass_kg;   ///< one lab particle
  std::optional<double> bed_mass_kg;        ///< /lab/particle_count lab particles
  std::vector<std::string> notes;           ///< what was checked, in words
};

struct Plan {
  std::string scene_name, scene_description;
  bool default_scene = false;
  std::vector<Effect> effects;
  ScaleVariables scale;     ///< of the recommended material
  ScaleChoice scene_scale;  ///< the scene's scale variables (status, bounds) before the search
  std::string objective;
  std::string ranking_rule;
  EndCriterion criterion = kDefaultEndCriterion;  ///< of every collision in the plan
  double tolerance = 0.05;                        ///< MatchOptions::tolerance
  int uncertainty_samples = 0;
  unsigned long long uncertainty_seed = 0;
  std::vector<UnknownSpread> unknown_spreads;
  std::vector<ScaledLength> lengths;          ///< at the recommended alpha
  std::vector<ScaledTime> observation_times;  ///< at the recommended lambda
  /// K' the recommended scale variables require of the particles [m^2/s^2] (empty without hertz).
  std::optional<double> target_elastic_constant_m2_s2;
  std::optional<double> original_elastic_constant_m2_s2;
  std::vector<CandidateMatch> candidates;  ///< the top ones, best first; candidates[0] is recommended
  std::size_t candidates_considered = 0;
  /// The scene's own particle material as a candidate (naive scaling with the best free
  /// variables; e.g. a centrifuge at n = 1/alpha), wherever it ranks; empty when filtered out.
  std::optional<CandidateMatch> original;
  std::vector<LabCollision> lab_collisions;
  std::optional<double> min_frame_rate_hz;  ///< frames_per_collision / shortest lab collision
  int frames_per_collision = 10;
  SimilarityReport naive;               ///< analyse_similarity at the recommended scale variables
  std::vector<DatabasePoint> database;  ///< every row with a Poisson ratio
  std::vector<std::string> warnings;    ///< original and recommended scaled system
  PlanLimits limits;
  std::vector<MismatchEntry> mismatch_budget;
  std::optional<bool> damping_checked;  ///< of the recommended material; empty without viscoelastic
  std::string damping_note;
};

/// Builds the plan. Throws InputError for invalid options or scenes.
Plan make_plan(const Scene& scene, const MaterialDatabase& db, const PlanOptions& options = {},
               bool default_scene = false);

}  // namespace grainscale
