#include "grainscale/scene.hpp"

#include <catch2/catch.hpp>

#include <cstring>

#include "grainscale/error.hpp"
#include "grainscale/input_file.hpp"
#include "grainscale/resolver.hpp"
#include "temp_dir.hpp"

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
  // The paper's Y, nu, rho first; the shipped surface energy and yield strength follow with theirs.
  CHECK(plexi->source.rfind("Y, nu, rho: Kuchling, Physik (1989), as cited by Pöschel et al. 2001", 0) == 0);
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

namespace {

// A scene with a /simulation block; `simulation` is the block's inner keys.
std::string with_simulation(const std::string& simulation) {
  return R"({"schema_version": 1, "effects": ["gravity", "hertz"], "gravity": {"acceleration": "9.81 m/s^2"},
    "particles": {"material": "steel", "radius": "5 cm"}, "lengths": {"system": "10 m"},
    "impact_speeds": {"min": "0.1 m/s", "max": "2 m/s"}, "lab": {"alpha": 16},
    "simulation": {)" +
         simulation + "}}";
}

const char* kSimulationKeys = R"("geometry": "inclined_plane", "slope": "15 deg", "particle_count": 1000,
    "box_height": "4 m", "duration": "30 s", "averaging": {"from": "10 s"})";

}  // namespace

TEST_CASE("the /simulation block: units, defaults from the rest of the scene") {
  const Scene s = parse_scene(with_simulation(kSimulationKeys), shipped_material_resolver(), "test.json");
  REQUIRE(s.simulation);
  const SimulationSpec& sim = *s.simulation;
  CHECK(sim.geometry == "inclined_plane");
  CHECK(sim.slope_rad == Approx(15 * 3.14159265358979323846 / 180).epsilon(1e-15));
  CHECK(sim.particle_count == 1000);
  CHECK(sim.radius_spread == 0.0);
  CHECK(sim.base == SimulationBase::rough);
  CHECK(sim.base_radius_m == Approx(0.05).epsilon(1e-15));
  CHECK(sim.periodic_length_m == 10.0);
  CHECK(sim.box_height_m == 4.0);
  CHECK(sim.duration_s == 30.0);
  CHECK(sim.averaging_from_s == 10.0);
  CHECK(sim.block_s == Approx(0.5).epsilon(1e-15));
  CHECK(sim.sample_s == Approx(0.02).epsilon(1e-15));
  CHECK(sim.profile_bin_m == Approx(0.1).epsilon(1e-15));
  CHECK(sim.profile_top_m == 4.0);
  CHECK(sim.size_classes == 16);
  CHECK(sim.radius_binning == RadiusBinning::snap);
  CHECK(sim.steps_per_collision == 40.0);
  CHECK(sim.reference_impact_speed_m_s == 2.0);
  CHECK(sim.end_criterion == EndCriterion::force);
  CHECK(sim.seed == 1);
  // Explicit values win; the radian works too.
  const Scene t = parse_scene(with_simulation(R"("geometry": "inclined_plane", "slope": "0.25 rad",
      "particle_count": 10, "radius_spread": 0.1, "base": "flat", "periodic_length": "3 m", "box_height": "1 m",
      "duration": "5 s", "averaging": {"from": "1 s", "block": "0.2 s", "sample": "0.01 s"},
      "profile": {"bin": "5 cm", "top": "0.5 m"}, "size_classes": 4, "radius_binning": "continuous",
      "steps_per_collision": 25, "reference_impact_speed": "1 m/s", "end_criterion": "overlap", "seed": 7)"),
                              shipped_material_resolver(), "test.json");
  const SimulationSpec& u = *t.simulation;
  CHECK(u.slope_rad == 0.25);
  CHECK(u.base == SimulationBase::flat);
  CHECK(u.periodic_length_m == 3.0);
  CHECK(u.block_s == Approx(0.2).epsilon(1e-15));
  CHECK(u.profile_bin_m == Approx(0.05).epsilon(1e-15));
  CHECK(u.size_classes == 4);
  CHECK(u.radius_binning == RadiusBinning::continuous);
  CHECK(u.reference_impact_speed_m_s == 1.0);
  CHECK(u.end_criterion == EndCriterion::overlap);
  CHECK(u.seed == 7);
  // A scene without the block has none.
  CHECK_FALSE(parse_scene(kMinimal, shipped_material_resolver()).simulation);
}

TEST_CASE("/simulation errors name the JSON pointer") {
  const std::string keys = kSimulationKeys;
  CHECK_THAT(message_of(with_simulation(keys + R"(, "partcle_count": 3)")),
             Catch::Contains("test.json: /simulation/partcle_count: unknown key"));
  std::string bare = keys;
  bare.replace(bare.find("\"15 deg\""), 8, "15");
  CHECK_THAT(message_of(with_simulation(bare)), Catch::Contains("/simulation/slope") && Catch::Contains("15 deg"));
  std::string metres = keys;
  metres.replace(metres.find("\"15 deg\""), 8, "\"15 m\"");
  CHECK_THAT(message_of(with_simulation(metres)),
             Catch::Contains("/simulation/slope") && Catch::Contains("wrong dimension"));
  std::string steep = keys;
  steep.replace(steep.find("\"15 deg\""), 8, "\"90 deg\"");
  CHECK_THAT(message_of(with_simulation(steep)), Catch::Contains("/simulation/slope") && Catch::Contains("[0, 90)"));
  std::string late = keys;
  late.replace(late.find("\"10 s\""), 6, "\"30 s\"");
  CHECK_THAT(message_of(with_simulation(late)),
             Catch::Contains("/simulation/averaging/from") && Catch::Contains("duration"));
  std::string fractional = keys;
  fractional.replace(fractional.find("1000"), 4, "10.5");
  CHECK_THAT(message_of(with_simulation(fractional)),
             Catch::Contains("/simulation/particle_count") && Catch::Contains("integer"));
  CHECK_THAT(message_of(with_simulation(keys + R"(, "base": "bumpy")")),
             Catch::Contains("/simulation/base") && Catch::Contains("\"rough\", \"flat\""));
  CHECK_THAT(message_of(with_simulation(keys + R"(, "base": "flat", "base_radius": "1 cm")")),
             Catch::Contains("/simulation/base_radius"));
  CHECK_THAT(message_of(with_simulation(keys + R"(, "size_classes": 65)")),
             Catch::Contains("/simulation/size_classes") && Catch::Contains("[1, 64]"));
  CHECK_THAT(message_of(with_simulation(keys + R"(, "radius_binning": "round")")),
             Catch::Contains("/simulation/radius_binning"));
  std::string no_geometry = keys.substr(keys.find("\"slope\""));
  CHECK_THAT(message_of(with_simulation(no_geometry)), Catch::Contains("/simulation") && Catch::Contains("geometry"));
}

TEST_CASE("deep JSON is refused at the nesting limit, and no error message prints a deep value") {
  auto nested = [](std::size_t depth) { return std::string(depth, '[') + std::string(depth, ']'); };
  // 100,000 nested arrays: the error path used to serialise the value recursively and crash.
  CHECK_THAT(message_of("{\"schema_version\": 1, \"effects\": " + nested(100000) + "}"),
             Catch::Matchers::Contains("/effects/0/0/0") && Catch::Matchers::Contains("nested deeper than 256"));
  // The limit counts the document's own object: 255 more levels pass the reader's depth check
  // (and fail the schema), 256 do not.
  CHECK_THAT(message_of("{\"schema_version\": " + nested(kMaxJsonDepth - 1) + "}"),
             Catch::Matchers::Contains("is not supported") && !Catch::Matchers::Contains("nested deeper"));
  CHECK_THAT(message_of("{\"schema_version\": " + nested(kMaxJsonDepth) + "}"),
             Catch::Matchers::Contains("nested deeper than 256"));
  // A deep (but allowed) value in a message is a short excerpt.
  const std::string message = message_of("{\"schema_version\": " + nested(200) + "}");
  CHECK(message.size() < 200);
  CHECK_THAT(message, Catch::Matchers::Contains("[[[[[[[[[[") && Catch::Matchers::Contains("..."));
}

TEST_CASE("valid JSON followed by a NUL byte and garbage is refused") {
  const std::string text = std::string(kMinimal) + std::string(1, '\0') + "garbage";
  CHECK_THAT(message_of(text),
             Catch::Matchers::Contains("test.json: byte ") && Catch::Matchers::Contains("a NUL byte"));
}

TEST_CASE("load_scene refuses a directory, a device and a file above the size limit before parsing") {
  test::TempDir dir;
  auto load_error = [](const std::string& path) {
    try {
      load_scene(path, shipped_material_resolver());
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  CHECK(load_error(dir.path().string()) == dir.path().string() + ": cannot read the scene file: it is a directory");
  CHECK_THAT(load_error("/dev/zero"), Catch::Matchers::Contains("/dev/zero: cannot read the scene file: it is larger "
                                                                "than 1 MiB"));
  const std::string big = dir.write("big.json", std::string(kMaxSceneFileBytes + 1, ' '));
  CHECK_THAT(load_error(big), Catch::Matchers::Contains("larger than 1 MiB"));
  const std::string exact =
      dir.write("exact.json", std::string(kMinimal) + std::string(kMaxSceneFileBytes - std::strlen(kMinimal), ' '));
  CHECK(load_error(exact) == "(no error)");
  CHECK_THAT(load_error(dir.file("missing.json")), Catch::Matchers::Contains("No such file or directory"));
}
