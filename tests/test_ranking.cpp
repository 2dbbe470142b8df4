// Ranking a physicist can trust (docs/ranking.md): unknowns cost, ties ordered by the practical
// rule, rounding noise is 0, the centrifuge's reason to exist ranks first, and the data
// uncertainty is propagated reproducibly.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

#include "cli_runner.hpp"
#include "grainscale/matcher.hpp"
#include "grainscale/materials.hpp"
#include "grainscale/plan.hpp"
#include "grainscale/scene.hpp"
#include "grainscale/resolver.hpp"
#include "material_fixtures.hpp"
#include "temp_dir.hpp"

using namespace grainscale;
using grainscale::test::run_cli;
using grainscale::test::TempDir;
using Run = grainscale::test::CliRun;

namespace {

Scene parse(const std::string& json, const MaterialResolver& r = shipped_material_resolver()) {
  return parse_scene(json, r, "test");
}

const CandidateMatch& named(const MatchResult& r, const std::string& name) {
  for (const CandidateMatch& c : r.candidates) {
    if (c.material.name == name) return c;
  }
  FAIL("no candidate " << name);
  throw 0;
}

// The paper's elastic-only centrifuge: steel, alpha = 0.05, n in [1, 100]. K' = alpha n K, so
// n = 1/alpha = 20 gives steel itself K' = K exactly (docs/ranking.md).
const char* kCentrifuge = R"js({"schema_version": 1, "name": "elastic centrifuge",
    "effects": ["gravity", "hertz"], "gravity": {"acceleration": "9.81 m/s^2"},
    "particles": {"material": "steel", "radius": "10 cm"}, "lengths": {"system": "10 m"},
    "impact_speeds": {"min": "0.05 m/s", "max": "2 m/s"},
    "lab": {"alpha": 0.05, "centrifuge_factor": {"min": 1, "max": 100}}})js";

CandidateMatch synthetic(const std::string& name, double objective, double alpha, double n, int unknowns,
                         bool original = false) {
  CandidateMatch c;
  c.material.name = name;
  c.objective = objective;
  c.scale.alpha = alpha;
  c.scale.centrifuge_factor = n;
  c.unknown_conditions.assign(static_cast<std::size_t>(unknowns), "particles damping_s");
  c.is_original = original;
  return c;
}

}  // namespace

TEST_CASE("a candidate measured 10 % off in A ranks above the same candidate with A unknown") {
  // The paper's plan scene: A' = lambda A = sqrt(0.1) 2e-5 s. A user copy of PMMA (acrylic) with
  // A = 1.1 A' costs (ln 1.1)^2 = 0.0091 for damping; the shipped row, A unknown, costs the
  // assumed spread (kDefaultUnknownLogSd^2 = 5.3 without shipped damping data).
  TempDir dir;
  MaterialDatabase db = test::user_db(dir.file("user.db"));
  Material pmma = *db.find("PMMA (acrylic)");
  pmma.name = "PMMA measured";
  pmma.aliases.clear();
  pmma.damping_s = 1.1 * std::sqrt(0.1) * 2e-5;
  pmma.damping_source = "test: 10 % above the required A'";
  db.add(pmma);
  const Scene scene = parse(default_plan_scene_json());
  const MatchResult r = match_materials(scene, db);
  const CandidateMatch& measured = named(r, "PMMA measured");
  const CandidateMatch& unknown = named(r, "PMMA (acrylic)");
  CHECK(measured.rank < unknown.rank);
  CHECK(measured.unknown_conditions.empty());
  CHECK(unknown.unknown_conditions.size() == 1);
  CHECK(measured.objective - unknown.known_objective == Approx(std::pow(std::log(1.1), 2)).epsilon(1e-6));
  CHECK(unknown.assumed_cost > std::pow(std::log(1.1), 2));
  CHECK(measured.damping_checked == std::optional<bool>(true));
}

TEST_CASE("the elastic centrifuge ranks the original steel at n = 20 first, rounding noise is 0") {
  const MaterialDatabase db;
  const MatchResult r = match_materials(parse(kCentrifuge), db);
  const CandidateMatch& best = r.candidates.front();
  CHECK(best.is_original);
  CHECK(best.material.name == "steel");
  CHECK(best.scale.centrifuge_factor == Approx(20.0).epsilon(1e-9));
  CHECK(best.objective == 0.0);  // below kObjectiveNoise: exactly 0, not 1e-30
  // Every exact tie is 0 and ordered by the practical rule after the original.
  for (std::size_t i = 1; i < r.candidates.size() && r.candidates[i].objective == 0.0; ++i) {
    const CandidateMatch& a = r.candidates[i - 1];
    const CandidateMatch& b = r.candidates[i];
    if (a.is_original) continue;
    CHECK(a.unknown_conditions.size() <= b.unknown_conditions.size());
  }
  REQUIRE(r.original);
  CHECK(r.original->rank == 1);
}

TEST_CASE("match --json always carries original_material with its scale variables and rank") {
  TempDir dir;
  const std::string scene = dir.write("centrifuge.json", kCentrifuge);
  const Run run = run_cli("match " + scene + " --json --top 3");
  REQUIRE(run.exit_code == 0);
  const auto doc = nlohmann::json::parse(run.out);
  CHECK(doc["criterion"] == "force");
  REQUIRE(doc["original_material"].is_object());
  CHECK(doc["original_material"]["name"] == "steel");
  CHECK(doc["original_material"]["rank"] == 1);
  CHECK(doc["original_material"]["centrifuge_factor"].get<double>() == Approx(20.0).epsilon(1e-9));
  CHECK(doc["candidates"][0]["objective"].get<double>() == 0.0);
  // Filtered out of the ranking (only polymers), it is still reported, with rank 0.
  const Run filtered = run_cli("match " + scene + " --json --top 3 --category polymer");
  REQUIRE(filtered.exit_code == 0);
  const auto f = nlohmann::json::parse(filtered.out);
  CHECK(f["original_material"]["name"] == "steel");
  CHECK(f["original_material"]["rank"] == 0);
}

TEST_CASE("exact ties: the original first, then fewer unknowns, smaller n, larger alpha, the name") {
  // Objectives that differ by rounding noise (below kObjectiveNoise) are the same.
  std::vector<CandidateMatch> c{synthetic("zeta", 1e-13, 0.05, 1.0, 0),
                                synthetic("alpha small", 0.0, 0.05, 1.0, 0),
                                synthetic("alpha large", 0.0, 0.1, 1.0, 0),
                                synthetic("centrifuge", 0.0, 0.1, 20.0, 0),
                                synthetic("unknowns", 0.0, 0.2, 1.0, 1),
                                synthetic("original", 2e-13, 0.01, 50.0, 2, true),
                                synthetic("worse", 1e-3, 0.5, 1.0, 0)};
  c[6].demotion_reasons.clear();
  rank_candidates(c);
  std::vector<std::string> order;
  for (const CandidateMatch& m : c) order.push_back(m.material.name);
  CHECK(order ==
        std::vector<std::string>{"original", "alpha large", "alpha small", "zeta", "centrifuge", "unknowns", "worse"});
  CHECK(c.front().rank == 1);
  CHECK(c.back().rank == 7);
}

TEST_CASE("a demoted candidate ranks after every plausible one, whatever its objective") {
  std::vector<CandidateMatch> c{synthetic("plastic", 0.0, 0.1, 1.0, 0), synthetic("elastic", 0.5, 0.1, 1.0, 0)};
  c[0].demotion_reasons.push_back("plastic above 0.1 m/s");
  rank_candidates(c);
  CHECK(c[0].material.name == "elastic");
  CHECK(c[1].material.name == "plastic");
}

TEST_CASE("a free alpha: among exact ties the larger alpha ranks first") {
  // No gravity: lambda is free and meets K' = (alpha/lambda)^2 K for any material, alpha is
  // bounded by the lab (docs/ranking.md). Two user copies of one polymer whose only difference is
  // the lab radius bound they allow through their alpha: the ties are ordered by alpha.
  const Scene scene = parse(R"js({"schema_version": 1, "effects": ["hertz"],
      "particles": {"material": "steel", "radius": "10 cm"}, "lengths": {"system": "10 m"},
      "impact_speeds": {"min": "0.1 m/s", "max": "1 m/s"},
      "lab": {"max_length": "2 m", "min_particle_radius": "1 mm"}})js");
  const MaterialDatabase db;
  const MatchResult r = match_materials(scene, db);
  REQUIRE(r.candidates.size() > 2);
  int compared = 0;
  for (std::size_t i = 1; i < r.candidates.size(); ++i) {
    const CandidateMatch& a = r.candidates[i - 1];
    const CandidateMatch& b = r.candidates[i];
    if (a.objective != b.objective || a.is_original || a.unknown_conditions.size() != b.unknown_conditions.size() ||
        a.scale.centrifuge_factor != b.scale.centrifuge_factor ||
        a.demotion_reasons.empty() != b.demotion_reasons.empty()) {
      continue;
    }
    ++compared;
    CHECK(a.scale.alpha >= b.scale.alpha);
  }
  CHECK(compared > 0);
}

TEST_CASE("the uncertainty is reproducible with a fixed seed and live with another") {
  const Run a = run_cli("plan --format json --samples 500 --seed 7");
  const Run b = run_cli("plan --format json --samples 500 --seed 7");
  const Run c = run_cli("plan --format json --samples 500 --seed 8");
  REQUIRE(a.exit_code == 0);
  CHECK(a.out == b.out);
  CHECK(a.out != c.out);
  const auto doc = nlohmann::json::parse(a.out);
  CHECK(doc["ranking"]["uncertainty_samples"] == 500);
  double total = 0.0;
  for (const auto& cand : doc["candidates"]) {
    const auto& u = cand["uncertainty"];
    REQUIRE(u.is_object());
    CHECK(u["objective_sd"].get<double>() >= 0.0);
    total += u["probability_best"].get<double>();
    for (const auto& cond : u["conditions"]) {
      if (!cond["probability_met"].is_null()) {
        CHECK(cond["probability_met"].get<double>() >= 0.0);
        CHECK(cond["probability_met"].get<double>() <= 1.0);
      }
    }
  }
  CHECK(total <= 1.0 + 1e-12);  // the top 5 of a distribution over all candidates
  CHECK(doc["candidates"][0]["uncertainty"]["indistinguishable_from_best"] == true);
}

TEST_CASE("relative uncertainty by provenance: stated where given, else the documented defaults") {
  SceneMaterial m;
  m.poisson_ratio = 0.0;  // so K's uncertainty is Y's and rho's alone
  m.source = "Y, nu, rho: [V] a data sheet";
  CHECK(relative_uncertainty(Property::elastic_constant, m) == Approx(std::hypot(0.05, 0.02)));
  m.source = "Y, nu, rho: [V] E; [H] rho";
  CHECK(relative_uncertainty(Property::elastic_constant, m) == Approx(std::hypot(0.10, 0.02)));
  m.category = "elastomer";
  CHECK(relative_uncertainty(Property::elastic_constant, m) == Approx(std::hypot(0.30, 0.02)));
  m.damping_s = 2e-6;
  m.damping_uncertainty_s = 1e-7;
  CHECK(relative_uncertainty(Property::damping, m) == Approx(0.05));
  m.damping_uncertainty_s.reset();
  CHECK(relative_uncertainty(Property::damping, m) == Approx(0.20));
  CHECK(relative_uncertainty(Property::friction, m) == Approx(0.30));
}

TEST_CASE("more candidates than kDetailedCandidates: all ranked, the best in full, the rest compact") {
  // 1100 user copies of PMMA with Young's moduli spread over +-5 %: with the 66 shipped candidates
  // more than kDetailedCandidates (docs/ranking.md, "Large databases").
  TempDir dir;
  MaterialDatabase db = test::user_db(dir.file("user.db"));
  const Material pmma = *db.find("PMMA (acrylic)");
  std::vector<Material> copies;
  for (int i = 0; i < 1100; ++i) {
    Material m = pmma;
    m.name = "PMMA copy " + std::to_string(i);
    m.aliases.clear();
    m.youngs_modulus_pa *= 0.95 + 0.1 * ((i * 7919) % 1100) / 1100.0;
    copies.push_back(m);
  }
  db.add_all(copies);
  const Scene scene = parse(default_plan_scene_json());
  MatchOptions o;
  o.uncertainty_samples = 20;
  const MatchResult shipped_only = match_materials(scene, MaterialDatabase());
  const MatchResult r = match_materials(scene, db, o);
  REQUIRE(r.candidates.size() == shipped_only.candidates.size() + 1100);
  REQUIRE(r.candidates.size() > kDetailedCandidates);
  for (std::size_t i = 0; i < r.candidates.size(); ++i) {
    const CandidateMatch& c = r.candidates[i];
    CAPTURE(i, c.material.name);
    CHECK(c.rank == static_cast<int>(i + 1));
    const bool detailed = i < kDetailedCandidates || c.is_original;
    CHECK(c.restitution.has_value() == detailed);
    CHECK(c.uncertainty.has_value() == detailed);
    CHECK(c.mismatches.empty() == !detailed);
    if (!detailed) CHECK(c.near_tie_with.empty());
    // Plausible first, then by objective (ties within 1e-9 relative may be in the practical order).
    if (i + 1 < r.candidates.size() && c.demotion_reasons.empty() == r.candidates[i + 1].demotion_reasons.empty()) {
      CHECK(c.objective <= r.candidates[i + 1].objective * (1 + 1e-9) + kObjectiveNoise);
    }
  }
  // The detailed ones are what a single-candidate match gives (an independent path through
  // match_candidate; its unknown costs use no database spreads, so only the known part is compared).
  for (std::size_t i : {std::size_t{0}, std::size_t{499}, kDetailedCandidates - 1}) {
    const CandidateMatch& c = r.candidates[i];
    CAPTURE(i, c.material.name);
    const CandidateMatch alone = match_candidate(scene, c.material, o);
    CHECK(alone.known_objective == c.known_objective);
    CHECK(alone.scale.alpha == c.scale.alpha);
    REQUIRE(alone.restitution.has_value());
    CHECK(alone.restitution->max_abs_diff == c.restitution->max_abs_diff);
    REQUIRE(alone.mismatches.size() == c.mismatches.size());
    for (std::size_t j = 0; j < c.mismatches.size(); ++j)
      CHECK(alone.mismatches[j].log_ratio == c.mismatches[j].log_ratio);
  }
}
