// The one range check (grainscale/validation.hpp) and InputError::field(). Expected texts are the
// message contract of docs/ROBUSTNESS.md ("<field> = <value> <unit> is out of range: <rule>"),
// written out by hand; the fields are the JSON pointers of docs/scene.md.
#include "grainscale/validation.hpp"

#include <catch2/catch.hpp>

#include <limits>
#include <string>

#include "grainscale/collision.hpp"
#include "grainscale/error.hpp"
#include "grainscale/lammps.hpp"
#include "grainscale/material_database.hpp"
#include "grainscale/resolver.hpp"
#include "grainscale/scene.hpp"

using namespace grainscale;

namespace {

struct Caught {
  std::string what;
  std::string field;
};

template <typename F>
Caught caught(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return {e.what(), e.field()};
  }
  return {"(no error)", "(no error)"};
}

}  // namespace

TEST_CASE("a range check names the field, the value with its unit and the rule, and field() is the field") {
  const Caught c = caught([] { require_positive("rel_tol", -1.0); });
  CHECK(c.what == "rel_tol = -1 is out of range: must be a finite number > 0");
  CHECK(c.field == "rel_tol");
  const Caught u = caught([] { require_non_negative("damping", -0.5, "s"); });
  CHECK(u.what == "damping = -0.5 s is out of range: must be a finite number >= 0");
  const Caught p = caught([] { require_poisson_ratio("poisson_ratio", 0.5); });
  CHECK(p.what == "poisson_ratio = 0.5 is out of range: must lie in (-1, 0.5)");
  const Caught n = caught([] { require_positive("radius", std::numeric_limits<double>::quiet_NaN(), "m"); });
  CHECK(n.what == "radius = nan m is out of range: must be a finite number > 0");
  const Caught i = caught([] { require_integer(false, "ranks", 0, "must lie in [1, 4096]"); });
  CHECK(i.what == "ranks = 0 is out of range: must lie in [1, 4096]");
  CHECK(i.field == "ranks");
}

TEST_CASE("the context prefixes the message but is not part of the field") {
  const Caught c = caught([] { require_positive("density_kg_m3", 0.0, "kg/m^3", "m.csv row 3 (line 4): "); });
  CHECK(c.what == "m.csv row 3 (line 4): density_kg_m3 = 0 kg/m^3 is out of range: must be a finite number > 0");
  CHECK(c.field == "density_kg_m3");
}

TEST_CASE("values inside the range pass, at the bounds as the rule says") {
  CHECK_NOTHROW(require_positive("x", 1e-300));
  CHECK_NOTHROW(require_non_negative("x", 0.0));
  CHECK_NOTHROW(require_in("x", 1.0, 1.0, 64.0, "[1, 64]"));
  CHECK_NOTHROW(require_in("x", 64.0, 1.0, 64.0, "[1, 64]"));
  CHECK_THROWS_AS(require_in("x", 64.5, 1.0, 64.0, "[1, 64]"), InputError);
  CHECK_THROWS_AS(require_poisson_ratio("x", -1.0), InputError);
}

TEST_CASE("a scene error carries the JSON pointer of its field through the file-name prefix") {
  const char* scene = R"({"schema_version": 1, "effects": ["hertz"],
    "particles": {"material": "steel", "radius": "1 cm"}, "lab": {"alpha": 0.5, "particle_count": 0}})";
  const Caught c = caught([&] { parse_scene(scene, shipped_material_resolver(), "test.json"); });
  CHECK(c.field == "/lab/particle_count");
  CHECK(c.what.rfind("test.json: /lab/particle_count = 0 ", 0) == 0);
  const char* density = R"({"schema_version": 1, "effects": ["hertz"],
    "particles": {"material": {"name": "x", "youngs_modulus": "1 GPa", "poisson_ratio": 0.3, "density": "-1 kg/m^3"},
                  "radius": "1 cm"}, "lab": {"alpha": 0.5}})";
  const Caught d = caught([&] { parse_scene(density, shipped_material_resolver(), "test.json"); });
  CHECK(d.field.rfind("/particles/material", 0) == 0);
}

TEST_CASE("the library owns the bound of the LAMMPS ranks: [1, 4096], named as the field, not a flag") {
  LammpsRunner runner;
  runner.ranks = 4096;
  CHECK_NOTHROW(runner.validate());
  runner.ranks = 4097;
  const Caught c = caught([&] { runner.validate(); });
  CHECK(c.what == "ranks = 4097 is out of range: must lie in [1, 4096]");
  CHECK(c.field == "ranks");
  runner.ranks = 0;
  CHECK(caught([&] { (void)find_lammps_executables(runner); }).field == "ranks");
}

TEST_CASE("options structs name their fields: collision, work-precision and database options") {
  CollisionOptions o;
  o.rel_tol = 1.0;
  CHECK(caught([&] { o.validate(); }).field == "rel_tol");
  o = CollisionOptions{};
  o.max_steps = 3;
  CHECK(caught([&] { o.validate(); }).field == "max_steps");
  MaterialDatabaseOptions d;
  d.busy_timeout_ms = -5;
  const Caught b = caught([&] { d.validate(); });
  CHECK(b.what == "busy_timeout_ms = -5 is out of range: must lie in [0, 600000] ms");
  CHECK(b.field == "busy_timeout_ms");
  MaterialFilter f;
  f.density_kg_m3 = {2000.0, 1000.0};
  CHECK(caught([&] { f.validate(); }).field == "density_kg_m3");
}

TEST_CASE("library messages name the field, never a CLI flag: the CLI adds the flag (cli/cli_support.cpp)") {
  MaterialDatabase shipped_only(MaterialDatabaseOptions{});
  Material m;
  m.name = "x";
  m.category = "metal";
  m.youngs_modulus_pa = 1e9;
  m.poisson_ratio = 0.3;
  m.density_kg_m3 = 1000.0;
  m.source = "s";
  const Caught w = caught([&] { shipped_only.add(m); });
  CHECK(w.field == "user_db_path");
  CHECK(w.what.find("--") == std::string::npos);
  ElasticMaterial e;
  e.youngs_modulus_pa = 2e11;
  e.poisson_ratio = 0.3;
  e.density_kg_m3 = 7800.0;  // no damping on either body
  const ContactPair pair = make_contact(Body::sphere(e, 0.01), Body::sphere(e, 0.01));
  const Caught d = caught([&] { (void)collision_scales(pair, 1.0); });
  CHECK(d.field == "damping");
  CHECK(d.what.find("--") == std::string::npos);
}
