#include "grainscale/scene.hpp"

#include <catch2/catch.hpp>

#include "grainscale/error.hpp"

using namespace grainscale;

namespace {

std::string message_of(const std::string& json) {
  try {
    parse_scene(json, shipped_material_resolver(), "test.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kMinimal = R"({"schema_version": 1, "effects": ["hertz"],
  "particles": {"material": "steel", "radius": "1 cm"}, "lab": {"alpha": 0.5}})";

}  // namespace

// The two rows are the paper's (Pöschel et al. 2001, worked example; Kuchling 1989).
TEST_CASE("the shipped resolver gives the paper's rows from the materials database") {
  // Pöschel et al. 2001, worked example: steel and plexiglass as printed in the paper.
  const MaterialResolver r = shipped_material_resolver();
  const auto steel = r.find("steel");
  REQUIRE(steel);
  CHECK(steel->youngs_modulus_pa == 2.06e11);
  CHECK(steel->poisson_ratio == 0.29);
  CHECK(steel->density_kg_m3 == 7700.0);
  CHECK_FALSE(steel->damping_s);
  const auto plexi = r.find("plexiglass");
  REQUIRE(plexi);
  CHECK(plexi->youngs_modulus_pa == 3.2e9);
  CHECK(plexi->poisson_ratio == 0.35);
  CHECK(plexi->density_kg_m3 == 1200.0);
  CHECK(plexi->source == "Y, nu, rho: Kuchling, Physik (1989), as cited by Pöschel et al. 2001");
  // Aliases resolve, case-insensitively (materials_db/materials.csv: "brass" is an alias of C26000).
  const auto brass = r.find("Brass");
  REQUIRE(brass);
  CHECK(brass->name == "brass C26000 (70/30 cartridge brass)");
  CHECK_FALSE(r.find("unobtainium"));
}

TEST_CASE("a minimal scene parses, with units converted to SI") {
  const Scene s = parse_scene(kMinimal, shipped_material_resolver());
  CHECK(s.effects == std::vector<Effect>{Effect::hertz});
  CHECK(s.particles.name == "steel");
  CHECK(*s.particle_radius_m == Approx(0.01).epsilon(1e-14));
  CHECK(*s.lab.alpha == 0.5);
  CHECK_FALSE(s.wall);
}

TEST_CASE("an inline material with a known name starts from the resolver's row") {
  const Scene s = parse_scene(R"({"schema_version": 1, "effects": ["hertz", "viscoelastic"],
    "particles": {"material": {"name": "steel", "damping": "20 us"}, "radius": 0.1},
    "impact_speeds": {"min": 1, "max": 1}, "lab": {"alpha": 0.1}})",
                              shipped_material_resolver());
  CHECK(s.particles.youngs_modulus_pa == 2.06e11);
  CHECK(*s.particles.damping_s == Approx(2e-5).epsilon(1e-14));
  CHECK(s.particles.source.find("overridden in the scene: damping") != std::string::npos);
}

TEST_CASE("material names go through the resolver that is passed in") {
  MaterialResolver r;
  r.description = "a test table";
  r.find = [](const std::string& name) -> std::optional<SceneMaterial> {
    if (name != "unobtainium") return std::nullopt;
    SceneMaterial m;
    m.name = name;
    m.youngs_modulus_pa = 1e9;
    m.poisson_ratio = 0.25;
    m.density_kg_m3 = 1000.0;
    m.source = "test";
    return m;
  };
  const std::string text = R"({"schema_version": 1, "effects": ["hertz"],
    "particles": {"material": "unobtainium", "radius": "1 mm"}, "lab": {"alpha": 2}})";
  CHECK(parse_scene(text, r).particles.youngs_modulus_pa == 1e9);
  try {
    parse_scene(kMinimal, r);
    FAIL("steel is not in the test table");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find("a test table") != std::string::npos);
  }
}

TEST_CASE("errors name the JSON pointer, the value and what is allowed") {
  CHECK_THAT(message_of(R"({"schema_version": 1, "effects": ["hertz"], "colour": 1,
    "particles": {"material": "steel", "radius": "1 cm"}})"),
             Catch::Contains("test.json: /colour: unknown key"));
  CHECK_THAT(message_of(R"({"schema_version": 1, "effects": ["hertz"],
    "particles": {"material": "steel", "radius": "5 kg"}})"),
             Catch::Contains("/particles/radius") && Catch::Contains("wrong dimension"));
  CHECK_THAT(message_of(R"({"schema_version": 1, "effects": ["hertz"],
    "particles": {"material": "steel", "radius": "1 cm", "radius": "2 cm"}})"),
             Catch::Contains("/particles/radius: duplicate key"));
  CHECK_THAT(message_of(R"({"schema_version": 1, "effects": ["hertz"], "gravity": {"acceleration": 9.81},
    "particles": {"material": "steel", "radius": "1 cm"}})"),
             Catch::Contains("/gravity") && Catch::Contains("not listed"));
  CHECK_THAT(message_of(R"({"schema_version": 1, "effects": ["hertz", "viscoelastic"],
    "particles": {"material": "steel", "radius": "1 cm"}, "impact_speeds": {"min": 1, "max": 2}})"),
             Catch::Contains("/particles/material") && Catch::Contains("needs"));
  CHECK_THAT(message_of(R"({"schema_version": 1, "effects": ["hertz"],
    "particles": {"material": {"name": "steel", "friction": 0.3}, "radius": "1 cm"}})"),
             Catch::Contains("/particles/material/friction") && Catch::Contains("coulomb_friction"));
  CHECK_THAT(message_of("{\"schema_version\": 1,"), Catch::Contains("malformed JSON"));
  CHECK_THAT(message_of(R"({"schema_version": 1, "effects": ["hertz"],
    "particles": {"material": "steel", "radius": "1 cm"}, "lengths": {"box": [1]}})"),
             Catch::Contains("/lengths/box"));
}
