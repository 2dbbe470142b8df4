// Numerical stress (issue 7): randomised parameters (fixed seeds) over wide ranges — radii 1e-6 to
// 10 m, Y 1e5 to 1e12 Pa, rho 10 to 2e4 kg/m^3, A 0 to 1e-2 s, impact speeds 1e-8 to 1e3 m/s,
// walls and radius ratios down to 1e-6 — through collide and the similarity engine (scale), in
// the library and a few through the CLI. Every call must give finite results or an InputError
// that names the field, its value and what is allowed, end within its step limit or report why
// not, and keep the restitution in [0, 1]. The step limit bounds each call's work; a hang is
// caught by CTest's timeout. No wall-clock asserts: on the shared 2-core machine they measure the
// load, not the code (solver timings are in bench/, docs/PERFORMANCE.md).
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <random>
#include <regex>
#include <sstream>
#include <string>

#include "cli_runner.hpp"
#include "grainscale/collision.hpp"
#include "grainscale/contact.hpp"
#include "grainscale/error.hpp"
#include "grainscale/materials.hpp"
#include "grainscale/matcher.hpp"
#include "grainscale/similarity.hpp"

using namespace grainscale;

namespace {

// A reduced step limit keeps each solve short; the property under test is that the limit holds
// and is reported, not that every extreme collision ends.
constexpr long kMaxSteps = 20000;

class Sampler {
 public:
  explicit Sampler(std::uint64_t seed) : rng_(seed) {}
  double log_uniform(double lo, double hi) {
    return std::exp(std::uniform_real_distribution<double>(std::log(lo), std::log(hi))(rng_));
  }
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  bool chance(double p) { return std::bernoulli_distribution(p)(rng_); }

  ElasticMaterial material() {
    ElasticMaterial m;
    m.youngs_modulus_pa = log_uniform(1e5, 1e12);
    m.poisson_ratio = uniform(-0.9, 0.49);
    m.density_kg_m3 = log_uniform(10.0, 2e4);
    m.damping_s = chance(0.1) ? 0.0 : log_uniform(1e-12, 1e-2);
    return m;
  }

 private:
  std::mt19937_64 rng_;
};

std::string describe(const ElasticMaterial& m) {
  std::ostringstream s;
  s.precision(17);
  s << "Y=" << m.youngs_modulus_pa << " nu=" << m.poisson_ratio << " rho=" << m.density_kg_m3
    << " A=" << m.damping_s.value_or(-1);
  return s.str();
}

SceneMaterial scene_material(const std::string& name, const ElasticMaterial& m) {
  SceneMaterial s;
  s.name = name;
  s.youngs_modulus_pa = m.youngs_modulus_pa;
  s.poisson_ratio = m.poisson_ratio;
  s.density_kg_m3 = m.density_kg_m3;
  s.damping_s = m.damping_s;
  return s;
}

// A scene with gravity, Hertz contact and viscoelastic damping, every number drawn from wide
// ranges: material, radius 1e-6..10 m, a wall (with probability `wall_chance`; none drawn when
// 0), impact speeds in [speed_lo, speed_hi], system length up to 1e6 radii, one observation time
// 1e-6..1e6 s, alpha 1e-3..1e3. `m` receives the particle material (for messages).
Scene sampled_scene(Sampler& sample, const std::string& name, double wall_chance, double speed_lo, double speed_hi,
                    ElasticMaterial& m) {
  Scene scene;
  scene.name = name;
  scene.effects = {Effect::gravity, Effect::hertz, Effect::viscoelastic};
  scene.gravity_m_s2 = 9.81;
  m = sample.material();
  scene.particles = scene_material("particle material", m);
  scene.particle_radius_m = sample.log_uniform(1e-6, 10.0);
  if (wall_chance > 0.0 && sample.chance(wall_chance)) scene.wall = scene_material("wall material", sample.material());
  const double g1 = sample.log_uniform(speed_lo, speed_hi), g2 = sample.log_uniform(speed_lo, speed_hi);
  scene.impact_speeds = SpeedRange{std::min(g1, g2), std::max(g1, g2)};
  scene.lengths = {{"system", *scene.particle_radius_m * sample.log_uniform(1.0, 1e6)}};
  scene.observation_times_s = {sample.log_uniform(1e-6, 1e6)};
  scene.lab.alpha = sample.log_uniform(1e-3, 1e3);
  return scene;
}

// An InputError of collide names what is wrong: a field with its value and allowed range
// ("body 1: youngs_modulus = 0 Pa is out of range: must be a finite number > 0", src/contact.cpp),
// or the inputs whose combination leaves double precision, with the derived quantity and value.
void check_collide_rejection(const std::string& message) {
  static const std::regex out_of_range(R"([a-z_0-9]+ = \S+ .*is out of range: must )");
  static const std::regex unrepresentable(R"( give [a-z_0-9 ()/^*]+ = \S+, outside the range of double precision)");
  INFO("message: " << message);
  CHECK((std::regex_search(message, out_of_range) || std::regex_search(message, unrepresentable)));
}

// A sampled scene is rejected for a material value (the sampler draws A = 0, which the
// viscoelastic effect refuses, in one case in ten): the message must name the JSON pointer of the
// field, print the value the scene holds there (read back from the scene here; format_number
// round-trips, so the comparison is exact), and say what is allowed.
double material_value(const SceneMaterial& m, const std::string& field) {
  if (field == "youngs_modulus") return m.youngs_modulus_pa;
  if (field == "poisson_ratio") return m.poisson_ratio;
  if (field == "density") return m.density_kg_m3;
  return m.damping_s.value_or(std::nan(""));  // "damping"
}

void check_scene_rejection(const Scene& scene, const std::string& message) {
  static const std::regex pattern(
      R"(^/(particles|wall)/material/(youngs_modulus|poisson_ratio|density|damping) = (\S+) is out of range: must )");
  INFO("message: " << message);
  std::smatch m;
  REQUIRE(std::regex_search(message, m, pattern));
  const bool wall = m[1] == "wall";
  REQUIRE((!wall || scene.wall.has_value()));
  CHECK(std::stod(m[3]) == material_value(wall ? *scene.wall : scene.particles, m[2]));
}

// The contract of one collision result.
void check_collision(const CollisionResult& r) {
  CHECK(r.solver.steps <= kMaxSteps);
  CHECK(std::isfinite(r.beta));
  if (r.ended) {
    CHECK(r.termination == Termination::ended);
    CHECK(std::isfinite(r.restitution));
    CHECK(r.restitution >= 0.0);
    CHECK(r.restitution <= 1.0);
    CHECK(std::isfinite(r.duration));
    CHECK(r.duration > 0.0);
    CHECK(std::isfinite(r.max_overlap));
  } else {
    CHECK(r.termination != Termination::ended);
    CHECK_FALSE(r.message.empty());
  }
}

}  // namespace

TEST_CASE("stress: collide over wide parameter ranges gives finite results or clear errors, bounded") {
  CollisionOptions options;
  options.max_steps = kMaxSteps;
  CollisionSolver solver(options);
  Sampler sample(20240601);
  int ended = 0, not_ended = 0, rejected = 0;
  for (int i = 0; i < 150; ++i) {
    const ElasticMaterial m1 = sample.material();
    const ElasticMaterial m2 = sample.chance(0.5) ? m1 : sample.material();
    const double r1 = sample.log_uniform(1e-6, 10.0);
    const bool wall = sample.chance(0.2);
    const double r2 = r1 * sample.log_uniform(1e-6, 1.0);
    const double speed = sample.log_uniform(1e-8, 1e3);
    const EndCriterion criterion = sample.chance(0.5) ? EndCriterion::overlap : EndCriterion::force;
    INFO("case " << i << ": body 1 " << describe(m1) << " R=" << r1 << ", body 2 " << describe(m2)
                 << (wall ? " wall" : " R=" + std::to_string(r2)) << ", g=" << speed << " m/s, "
                 << to_string(criterion));
    try {
      const ContactPair pair = make_contact(Body::sphere(m1, r1), wall ? Body::wall(m2) : Body::sphere(m2, r2));
      const PhysicalCollision c = collide(pair, speed, criterion, solver);
      check_collision(c.result);
      if (c.result.ended) {
        ++ended;
        CHECK(std::isfinite(c.duration_s));
        CHECK(c.duration_s > 0.0);
        CHECK(std::isfinite(c.max_overlap_m));
        CHECK(std::isfinite(c.peak_force_n));
      } else {
        ++not_ended;
      }
    } catch (const InputError& e) {
      ++rejected;
      check_collide_rejection(e.what());
    }
  }
  WARN("collide stress: " << ended << " ended, " << not_ended << " reported not ended, " << rejected << " rejected");
  CHECK(ended > 100);  // the ranges are physical: most collisions must end within the limit
}

TEST_CASE("stress: scale (similarity engine) over wide parameter ranges stays finite and bounded") {
  Sampler sample(77);
  SimilarityOptions options;
  options.collision.max_steps = kMaxSteps;
  options.speed_samples = 2;
  int analysed = 0, rejected = 0;
  for (int i = 0; i < 25; ++i) {
    ElasticMaterial m;
    Scene scene = sampled_scene(sample, "stress " + std::to_string(i), 0.5, 1e-8, 1e3, m);
    INFO("scene " << i << ": " << describe(m) << " R=" << *scene.particle_radius_m << " alpha=" << *scene.lab.alpha
                  << " speeds " << scene.impact_speeds->min_m_s << ".." << scene.impact_speeds->max_m_s
                  << (scene.wall ? " with wall" : ""));
    try {
      scene.validate();
      const SimilarityReport report = analyse_similarity(scene, {}, options);
      ++analysed;
      CHECK(std::isfinite(report.scale.values.alpha));
      CHECK(std::isfinite(report.scale.values.time_factor));
      for (const Condition& c : report.conditions) {
        CHECK(std::isfinite(c.required_value));
        CHECK(std::isfinite(c.original_value));
      }
      for (const ScaledLength& l : report.lengths) CHECK(std::isfinite(l.scaled_m));
      for (const ScaledTime& t : report.observation_times) CHECK(std::isfinite(t.scaled_s));
      if (report.naive.beta_factor) CHECK(std::isfinite(*report.naive.beta_factor));
      for (const CollisionComparison& c : report.naive.collisions) {
        check_collision(c.original);
        check_collision(c.scaled);
        check_collision(c.naive);
      }
    } catch (const InputError& e) {
      ++rejected;
      WARN("scene " << i << " rejected: " << e.what());
      check_scene_rejection(scene, e.what());
    }
  }
  WARN("scale stress: " << analysed << " analysed, " << rejected << " rejected");
  CHECK(analysed > 15);
}

TEST_CASE("stress: extreme collide and scale calls through the CLI exit 0 or 2, never crash") {
  struct Case {
    std::string args;
  };
  const std::vector<Case> cases = {
      {"collide --youngs 1e5 --poisson 0.49 --density 2e4 --damping 1e-2 --radius 1e-6 --speed 1e3 --max-steps 20000 "
       "--json"},
      {"collide --youngs 1e12 --poisson -0.9 --density 10 --damping 0 --radius 10 --speed 1e-8 --json"},
      {"collide --youngs 1e12 --poisson 0.3 --density 10 --damping 1e-2 --radius 10 --radius2 1e-5 --speed 1e-8 "
       "--max-steps 20000 --json"},
      {"collide --youngs 1e5 --poisson 0.3 --density 2e4 --damping 1e-12 --radius 1e-6 --wall --speed 1e3 --json"},
      {"collide --beta 1e8 --max-steps 20000 --json"},
      {"collide --beta 1e-300 --json"},
      {"scale --alpha 1e-3 --youngs 1e5 --poisson 0.49 --density 2e4 --damping 1e-2 --radius 1e-6 --speed 1e-8 1e3 "
       "--json"},
      {"scale --alpha 1e3 --youngs 1e12 --poisson 0.3 --density 10 --damping 1e-12 --radius 10 --speed 1e-8 --json"},
  };
  for (const Case& c : cases) {
    INFO(c.args);
    const auto r = grainscale::test::run_cli(c.args);
    INFO(r.err);
    REQUIRE((r.exit_code == 0 || r.exit_code == 2));
    if (r.exit_code == 2) {
      CHECK(r.err.find("error:") != std::string::npos);
      continue;
    }
    const auto doc = nlohmann::json::parse(r.out);
    // Every restitution printed (flat or per criterion, or per comparison in scale) is in [0, 1].
    std::vector<const nlohmann::json*> stack{&doc};
    int restitutions = 0, not_ended = 0;
    while (!stack.empty()) {
      const nlohmann::json* j = stack.back();
      stack.pop_back();
      if (j->is_object()) {
        for (auto it = j->begin(); it != j->end(); ++it) {
          if (it.key() == "restitution" && it->is_number()) {
            ++restitutions;
            CHECK(it->get<double>() >= 0.0);
            CHECK(it->get<double>() <= 1.0);
          }
          if (it.key() == "ended" && it->is_boolean() && !it->get<bool>()) {
            ++not_ended;  // a collide result that did not end: it must say why
            // (solver_failure would exit 1 since the large-beta fix, docs/collision.md; kept in the set)
            const std::string why = j->value("termination", "");
            CHECK((why == "step_limit" || why == "horizon" || why == "solver_failure"));
            CHECK_FALSE(j->value("message", "").empty());
          }
          stack.push_back(&*it);
        }
      } else if (j->is_array()) {
        for (const auto& e : *j) stack.push_back(&e);
      }
    }
    CHECK(restitutions + not_ended > 0);
  }
}

// The substitute search over sampled scenes: every candidate's optimum is finite, every
// restitution of the comparison in [0, 1], the ranking complete, and each call bounded; or the
// scene is rejected with an InputError. Candidates: the shipped glasses (a handful of rows), so
// the test stays short; the contract does not depend on which rows.
TEST_CASE("stress: match (substitute search) over wide parameter ranges stays finite and bounded") {
  Sampler sample(2026);
  const MaterialDatabase db;
  MatchOptions options;
  options.category = "glass";
  options.speed_samples = 3;
  int matched = 0, rejected = 0, candidates = 0;
  for (int i = 0; i < 12; ++i) {
    ElasticMaterial m;
    Scene scene = sampled_scene(sample, "match stress " + std::to_string(i), 0.0, 1e-6, 1e2, m);
    INFO("scene " << i << ": " << describe(m) << " R=" << *scene.particle_radius_m << " alpha=" << *scene.lab.alpha
                  << " speeds " << scene.impact_speeds->min_m_s << ".." << scene.impact_speeds->max_m_s);
    try {
      scene.validate();
      const MatchResult result = match_materials(scene, db, options);
      ++matched;
      REQUIRE(!result.candidates.empty());
      for (std::size_t k = 0; k < result.candidates.size(); ++k) {
        const CandidateMatch& c = result.candidates[k];
        INFO("candidate " << c.material.name);
        ++candidates;
        CHECK(c.rank == static_cast<int>(k) + 1);
        CHECK(std::isfinite(c.objective));
        CHECK(c.objective >= 0.0);
        CHECK(std::isfinite(c.scale.alpha));
        CHECK(std::isfinite(c.scale.time_factor));
        for (const ConditionMismatch& mm : c.mismatches) {
          CHECK(std::isfinite(mm.condition.required_value));
          if (mm.log_ratio) CHECK(std::isfinite(*mm.log_ratio));
        }
        if (c.restitution) {
          CHECK(std::isfinite(c.restitution->max_abs_diff));
          for (const RestitutionSample& r : c.restitution->samples) {
            CHECK(r.original_restitution >= 0.0);
            CHECK(r.original_restitution <= 1.0);
            CHECK(r.scaled_restitution >= 0.0);
            CHECK(r.scaled_restitution <= 1.0);
            CHECK(std::isfinite(r.original_duration_s));
            CHECK(std::isfinite(r.scaled_duration_s));
          }
        }
      }
    } catch (const InputError& e) {
      ++rejected;
      WARN("scene " << i << " rejected: " << e.what());
      check_scene_rejection(scene, e.what());
    }
  }
  WARN("match stress: " << matched << " scenes matched (" << candidates << " candidates), " << rejected << " rejected");
  CHECK(matched > 6);
}
