// grainscale/matcher.hpp — the substitute search (docs/model.md §4.1): for every candidate lab material,
// NLopt chooses the continuous scale variables the scene leaves free (alpha inside the lab
// bounds, the time factor lambda without gravity, the centrifuge factor n inside its range) to
// minimise the mismatch of the similarity conditions; candidates are ranked by what remains.
//
// The mismatch of one condition is similarity.hpp's mismatch(): m = ln(candidate / required).
// The objective is the sum of m^2 over the conditions the candidate knows (all weights 1; a
// condition whose value the candidate lacks, e.g. an unknown damping constant A, is left out and
// listed in `unknown_conditions`). The scale variables are chosen lexicographically:
//   stage 1: minimise the sum of m^2 of the "scale" conditions — gravity and the elastic constant
//            K (hertz). These fix the time unit of the contact mechanics: with K met, the
//            collision duration over the flow's time unit and the overlap over the radius are the
//            original's. With a free variable (n or lambda) they can be met exactly for any
//            material, which is how the tool finds e.g. a centrifuge at n = 1/alpha for the
//            original material itself;
//   stage 2: with the stage-1 mismatches held (to 1e-12), minimise the sum of m^2 of the others
//            (damping, friction, cohesion, fluid) with whatever freedom remains.
// The ranking uses the total (stage 1 + stage 2) sum of squares.
//
// Hard limit (nonlinear inequality constraint): the scaled system must stay quasi-static,
// g'_max / c' <= max(0.01, g_max / c) with c = sqrt(Y / rho) (docs/model.md §2.9; never stricter than
// the original already is). The lab bounds are bound constraints.
//
// What the mismatch does to the dynamics: the restitution of the scaled particle-particle
// collision eps'(g') against the original's eps(g) over the scene's impact-speed range (g' =
// (alpha / lambda) g), from the master curve (or the collision solver, per RestitutionModel), and
// the collision duration over the system's time unit (sqrt(L / G) with gravity, L / g_max
// without; L the largest scene length; scaled: lambda times that).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "grainscale/collision.hpp"
#include "grainscale/fluids.hpp"
#include "grainscale/limits.hpp"
#include "grainscale/master_curve.hpp"
#include "grainscale/material_database.hpp"
#include "grainscale/scene.hpp"
#include "grainscale/similarity.hpp"

namespace grainscale {

struct MatchOptions {
  /// Replaces the scene's `candidates` block: only database rows of this category (one of
  /// material_categories()). Empty: the scene's filter, or every row with a Poisson ratio.
  std::optional<std::string> category;
  /// How the restitution comparison is computed (default: master curve where it covers beta and
  /// meets required_accuracy, else the solver).
  RestitutionModel restitution;
  EndCriterion criterion = kDefaultEndCriterion;
  /// Impact speeds sampled geometrically in the scene's range for the comparison, in [2, 1000]
  /// (one sample when min == max).
  int speed_samples = 16;
  /// Candidates whose objectives differ by less than this fraction of the larger are near ties,
  /// in [0, 1].
  double near_tie_relative = 1e-3;
  /// The quasi-static limit g/c of the hard constraint, in (0, 1] (default: limits.hpp).
  double max_speed_over_sound_speed = kQuasiStaticMaxSpeedOverSoundSpeed;
  /// Objective evaluations per optimisation stage, in [10, 1e6].
  int max_evaluations = 4000;
  /// Monte Carlo samples of the data uncertainty (docs/ranking.md), in [0, 1e6]; 0: none.
  int uncertainty_samples = 1000;
  /// Seed of the uncertainty samples: the same seed gives the same output.
  unsigned long long uncertainty_seed = 20010701;
  /// A condition is met when |candidate / required - 1| <= tolerance (in log terms,
  /// |ln(candidate / required)| <= ln(1 + tolerance)), in (0, 1).
  double tolerance = 0.05;
  /// The lab fluids the search may choose from when the scene lists stokes_drag or buoyancy
  /// (match_materials() fills it from the database when empty). Empty: the scene's own fluid.
  std::vector<FluidRecord> lab_fluids;
  /// Throws InputError naming the field, its value and the allowed range.
  void validate() const;
};

/// One condition at the candidate's optimum.
struct ConditionMismatch {
  Condition condition;                    ///< required value at the candidate's scale variables
  std::optional<double> candidate_value;  ///< what the candidate (or the lab) provides
  std::optional<double> log_ratio;        ///< ln(candidate / required); empty when unknown
  std::optional<double> percent;          ///< 100 (candidate / required - 1)
  int stage = 1;                          ///< 1: scale conditions (gravity, K), 2: the others
};

struct RestitutionSample {
  double impact_speed_m_s = 0.0;         ///< original g
  double scaled_impact_speed_m_s = 0.0;  ///< g' = (alpha / lambda) g
  double original_beta = 0.0, scaled_beta = 0.0;
  double original_restitution = 1.0, scaled_restitution = 1.0;
  double original_duration_s = 0.0, scaled_duration_s = 0.0;  ///< by the criterion in use
  /// The force-end (physical) duration of the scaled collision: the validity check and the camera
  /// use it whatever the criterion.
  double scaled_physical_duration_s = 0.0;
};

/// The scaled particle-particle collision against the original's over the impact-speed range.
struct RestitutionComparison {
  /// "candidate" (its own A), "required" (A' = lambda A assumed: the candidate's A is unknown,
  /// so this shows what the elastic mismatch alone does), or "elastic" (no viscoelastic effect).
  std::string damping_used;
  double max_abs_diff = 0.0;   ///< max |eps'(g') - eps(g)|
  double mean_abs_diff = 0.0;  ///< mean over the samples
  std::string time_unit;       ///< what the duration ratios divide by
  double time_unit_s = 0.0, scaled_time_unit_s = 0.0;
  double original_duration_over_time_unit = 0.0;  ///< longest collision (lowest speed) / T
  double scaled_duration_over_time_unit = 0.0;    ///< longest scaled collision / T'
  std::string restitution_source;                 ///< "master_curve", "solver" or "master_curve+solver"
  std::vector<RestitutionSample> samples;
};

struct OptimizerSummary {
  std::vector<std::string> variables;  ///< the free scale variables ("alpha", ...)
  std::string algorithm;               ///< NLopt algorithm names, or "none (no free variable)"
  std::string start;                   ///< where the local search started
  std::string termination;             ///< NLopt's result of the last stage
  int evaluations = 0;
  bool constraint_satisfied = true;  ///< the quasi-static hard limit holds at the optimum
};

/// The probability that one condition is met within MatchOptions::tolerance, over the samples.
struct ConditionProbability {
  std::string condition;              ///< "particles elastic_constant_m2_s2"
  std::optional<double> probability;  ///< empty for an unknown (assumed) condition
};

/// What the data uncertainty does to one candidate (docs/ranking.md): the objective over the
/// Monte Carlo samples at the candidate's scale variables.
struct CandidateUncertainty {
  double objective_mean = 0.0;
  double objective_sd = 0.0;
  double probability_best = 0.0;               ///< fraction of samples in which it has the smallest objective
  double probability_beats_recommended = 0.0;  ///< fraction in which its objective is below rank 1's
  /// probability_beats_recommended >= kIndistinguishableProbability (rank 1 itself: true).
  bool indistinguishable_from_best = false;
  std::vector<ConditionProbability> conditions;
};
/// A candidate that beats the recommended one in at least this fraction of the samples is not
/// distinguishable from it.
inline constexpr double kIndistinguishableProbability = 0.05;
/// Objectives below this are rounding noise and are 0; objectives closer than this (or 1e-9
/// relative) are ties, ordered by the practical rule of docs/ranking.md.
inline constexpr double kObjectiveNoise = 1e-12;
/// Only the candidates ranked 1 to kDetailedCandidates (the most `--top` can print) get the
/// restitution comparison, the uncertainty samples and the names of their near ties; every
/// candidate is optimised, ranked and counted (docs/ranking.md, "Large databases").
inline constexpr std::size_t kDetailedCandidates = 1000;

struct CandidateMatch {
  SceneMaterial material;    ///< source = provenance of every number
  std::string category;      ///< database category ("" for a material given in the scene only)
  bool is_original = false;  ///< the scene's own particle material (with its inline values)
  ScaleVariables scale;      ///< optimum
  std::vector<ConditionMismatch> mismatches;
  /// known_objective + assumed_cost: what the ranking uses (0 below kObjectiveNoise).
  double objective = 0.0;
  double known_objective = 0.0;  ///< sum of squared log-ratios over the known conditions
  /// Sum over the unknown conditions of the expected squared log-ratio were the value a typical
  /// member of the candidate's category: (mean of ln - ln required)^2 + sd^2 of that property's
  /// log among the database materials that know it (docs/ranking.md): an unknown is never free.
  double assumed_cost = 0.0;
  int known_conditions = 0;                     ///< conditions checked with the candidate's data
  std::vector<std::string> unknown_conditions;  ///< property names the candidate lacks (assumed)
  /// Empty with uncertainty_samples = 0, and past rank kDetailedCandidates.
  std::optional<CandidateUncertainty> uncertainty;
  /// The lab fluid chosen for the candidate (its label), when the scene lists a fluid effect and
  /// the search had fluids to choose from.
  std::optional<FluidRecord> lab_fluid;
  /// Why the candidate is ranked after every plausible one (plastic lab collisions, ...); empty:
  /// plausible.
  std::vector<std::string> demotion_reasons;
  /// Highest lab impact speed g'_max = g_max alpha / lambda [m/s] (empty without speeds).
  std::optional<double> lab_max_impact_speed_m_s;
  /// Impact speed at which a lab particle-particle collision first yields (docs/limits.md; empty
  /// without a yield strength or without hertz, radius and speeds).
  std::optional<double> lab_yield_speed_m_s;
  /// Empty when the scene has no viscoelastic effect; false: A unknown, ranked without it.
  std::optional<bool> damping_checked;
  /// Empty without hertz/radius/speeds, and past rank kDetailedCandidates.
  std::optional<RestitutionComparison> restitution;
  /// Names of candidates within near_tie_relative (at most 20; none past rank kDetailedCandidates).
  std::vector<std::string> near_tie_with;
  std::size_t near_tie_count = 0;     ///< how many there are in all
  std::vector<std::string> warnings;  ///< model validity of the scaled system
  OptimizerSummary optimizer;
  int rank = 0;  ///< 1 = best
};

/// The cost of an unknown property: the spread of its logarithm among the database materials of
/// one category (docs/ranking.md).
struct UnknownSpread {
  std::string property;            ///< "damping_s", ...
  std::string category;            ///< "" : over every category (the fallback)
  int materials = 0;               ///< how many materials know it (0: the documented default)
  double log_sd = 0.0;             ///< standard deviation of ln(value)
  std::optional<double> log_mean;  ///< mean of ln(value); empty for the default
};
/// The spread used when fewer than two materials know a property: one decade.
inline constexpr double kDefaultUnknownLogSd = 2.302585092994046;

struct MatchResult {
  ScaleChoice scale;  ///< the scene's scale variables before the search (status, bounds)
  EndCriterion criterion = kDefaultEndCriterion;
  double tolerance = 0.05;
  int uncertainty_samples = 0;
  unsigned long long uncertainty_seed = 0;
  std::vector<UnknownSpread> unknown_spreads;  ///< those that were used
  std::string ranking_rule;                    ///< ties and demotions, in words
  std::vector<std::string> free_variables;
  std::string objective;                   ///< the weighting, in words
  std::vector<CandidateMatch> candidates;  ///< ranked, best first (all of them)
  /// The scene's own particle material as a candidate, always (rank 0 when the candidate filter
  /// leaves it out of the ranking).
  std::optional<CandidateMatch> original;
  std::size_t skipped_without_poisson_ratio = 0;
};

/// Impact speed [m/s] at which two equal spheres of `material` and `radius_m` first yield
/// (yield_onset_speed_m_s of limits.hpp, von Mises); empty without a yield strength.
std::optional<double> first_yield_speed_m_s(const SceneMaterial& material, double radius_m);

/// Optimises the scale variables for one candidate material (used for the particles and, when
/// the scene has a wall, for the wall too: one lab material).
CandidateMatch match_candidate(const Scene& scene, const SceneMaterial& candidate, const MatchOptions& options = {});

/// Every candidate of the database (filtered by options.category or the scene's `candidates`)
/// plus the scene's own particle material, ranked. Throws InputError for invalid options or a
/// filter that leaves no candidate.
MatchResult match_materials(const Scene& scene, const MaterialDatabase& db, const MatchOptions& options = {});

/// Orders candidates as match_materials() does and sets their ranks: plausible ones (no
/// demotion_reasons) first, each part by objective; objectives within kObjectiveNoise (or 1e-9
/// relative) are ties, ordered by the practical rule of docs/ranking.md: the original material,
/// fewer unknown conditions, the smaller centrifuge factor, the larger alpha, the name.
void rank_candidates(std::vector<CandidateMatch>& candidates);

/// The relative one-sigma uncertainty (of the logarithm) of a material's property by the
/// documented rules (docs/ranking.md): the stated uncertainty where the row has one, else a
/// default by provenance tag and category. `fluid_record`: the lab fluid's row, for fluid properties.
double relative_uncertainty(Property property, const SceneMaterial& material,
                            const std::optional<FluidRecord>& fluid_record = std::nullopt);

}  // namespace grainscale
