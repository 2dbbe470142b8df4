// Golden tests of `grainscale scale`: the real binary on the shipped examples, JSON checked.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace {

struct Run {
  int exit_code = -1;
  std::string out;  // stdout and stderr
};

Run run(const std::string& args) {
  const std::string command = std::string(GRAINSCALE_CLI) + " " + args + " 2>&1";
  Run r;
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe);
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), pipe)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

nlohmann::json run_json(const std::string& args) {
  const Run r = run(args + " --json");
  INFO(r.out);
  REQUIRE(r.exit_code == 0);
  return nlohmann::json::parse(r.out);
}

const std::string kExamples = GRAINSCALE_EXAMPLES_DIR;
constexpr double kRel = 1e-12;  // JSON prints doubles round-trip exactly; only the arithmetic differs

}  // namespace

// Pöschel et al. 2001, Table I (alpha = 1/16 and 16).
TEST_CASE("scale prints Table I") {
  const auto small = run_json("scale " + kExamples + "/table1_inclined_plane.json");
  CHECK(small["alpha"].get<double>() == 0.0625);
  CHECK(small["time_factor"].get<double>() == Approx(0.25).epsilon(kRel));
  CHECK(small["centrifuge_factor"].get<double>() == 1.0);
  CHECK(small["lengths"]["plane"]["scaled_m"].get<double>() == Approx(0.625).epsilon(kRel));
  CHECK(small["lengths"]["particle_diameter"]["scaled_m"].get<double>() == Approx(6.25e-3).epsilon(kRel));
  const auto& p = small["materials"]["particles"];
  CHECK(p["plane_strain_modulus_pa"]["required_at_original_density"].get<double>() == Approx(0.5e9).epsilon(kRel));
  CHECK(p["damping_s"]["required"].get<double>() == Approx(5e-6).epsilon(kRel));
  CHECK(p["friction"]["required"].get<double>() == 0.1);

  const auto big = run_json("scale " + kExamples + "/table1_inclined_plane.json --alpha 16");
  CHECK(big["lengths"]["plane"]["scaled_m"].get<double>() == Approx(160.0).epsilon(kRel));
  CHECK(big["lengths"]["particle_diameter"]["scaled_m"].get<double>() == Approx(1.6).epsilon(kRel));
  const auto& q = big["materials"]["particles"];
  CHECK(q["plane_strain_modulus_pa"]["required_at_original_density"].get<double>() == Approx(128e9).epsilon(kRel));
  CHECK(q["damping_s"]["required"].get<double>() == Approx(8e-5).epsilon(kRel));
  CHECK(big["naive_scaling"]["beta_factor"].get<double>() == Approx(std::pow(16.0, -0.9)).epsilon(kRel));
  for (const auto& c : big["naive_scaling"]["collisions"]) {
    CHECK(c["scaled"]["restitution"].get<double>() == Approx(c["original"]["restitution"].get<double>()).epsilon(kRel));
  }
}

// The paper's worked example: K' = 0.29e7 m^2/s^2, 100 s -> 31.6 s (alpha = 0.1).
TEST_CASE("scale without a scene: --alpha 0.1 --material steel --time 100") {
  const auto j = run_json("scale --alpha 0.1 --material steel --time 100");
  CHECK(j["materials"]["particles"]["elastic_constant_m2_s2"]["required"].get<double>() ==
        Approx(0.1 * 2.06e11 / (7700.0 * (1.0 - 0.29 * 0.29))).epsilon(kRel));
  CHECK(j["observation_times"][0]["scaled_s"].get<double>() == Approx(100.0 * std::sqrt(0.1)).epsilon(kRel));
  // steel has no A and no mu in the built-in table: no viscoelastic, no friction condition.
  CHECK(j["effects"] == nlohmann::json({"gravity", "hertz"}));
  CHECK_FALSE(j["materials"]["particles"].contains("damping_s"));
  CHECK(j["collision_solves"].get<long>() == 0);

  const auto e = run_json(
      "scale --alpha 0.1 --youngs 2.06e11 --poisson 0.29 --density 7700 --damping 2e-5 "
      "--friction 0.1 --radius 0.1 --speed 0.05 --speed 2");
  CHECK(e["materials"]["particles"]["damping_s"]["required"].get<double>() ==
        Approx(2e-5 * std::sqrt(0.1)).epsilon(kRel));
  CHECK(e["naive_scaling"]["collisions"].size() == 3);
}

TEST_CASE("scale usage errors exit 2 and name the flag") {
  Run r = run("scale --material steel");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.out, Catch::Contains("--alpha"));
  r = run("scale --alpha 0 --material steel");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.out, Catch::Contains("--alpha = 0"));
  r = run("scale " + kExamples + "/steel_spheres.json --material steel");
  CHECK(r.exit_code == 2);
  r = run("scale " + kExamples + "/steel_spheres.json --time-factor 0.5");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.out, Catch::Contains("--time-factor"));
  r = run("scale /nonexistent/scene.json");
  CHECK(r.exit_code == 2);
  r = run("scale --help");
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("docs/scene.md"));
}
