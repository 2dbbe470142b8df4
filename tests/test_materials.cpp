// Tests of the materials module: the shipped table (against the paper and the plausibility
// ranges of materials_db/README.md), lookups, the elastic-constant search, and the user database
// (transactions, duplicates, hostile names, corrupt/newer/locked/missing files).
#include <catch2/catch.hpp>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "grainscale/error.hpp"
#include "grainscale/materials.hpp"
#include "sqlite_handles.hpp"
#include "material_fixtures.hpp"
#include "skip.hpp"
#include "temp_dir.hpp"

using namespace grainscale;
using grainscale::test::TempDir;

namespace {

// The paper's source string, exactly as materials_db/README.md requires it.
const char* kPaperSource = "Kuchling, Physik (1989), as cited by Pöschel et al. 2001";

Material sample(const std::string& name) { return test::sample_material(name); }
using test::user_count;
using test::user_db;

}  // namespace

TEST_CASE("shipped table holds the paper's steel and plexiglass exactly") {
  const MaterialDatabase db;
  // Pöschel, Saluëña & Schwager, PRE 64, 011308 (2001), worked example (docs/model.md §1):
  // steel Y = 20.6e10 Pa, nu = 0.29, rho = 7700; plexiglass Y = 0.32e10 Pa, nu = 0.35, rho = 1200.
  const Material steel = db.get("steel");
  CHECK(steel.youngs_modulus_pa == 2.06e11);
  CHECK(*steel.poisson_ratio == 0.29);
  CHECK(steel.density_kg_m3 == 7700.0);
  CHECK(steel.source == kPaperSource);
  CHECK(steel.origin == MaterialOrigin::shipped);
  const Material plexi = db.get("plexiglass");
  CHECK(plexi.youngs_modulus_pa == 3.2e9);
  CHECK(*plexi.poisson_ratio == 0.35);
  CHECK(plexi.density_kg_m3 == 1200.0);
  CHECK(plexi.source == kPaperSource);
  // K = Y/(rho(1-nu^2)): the paper quotes 0.304e7 for plexiglass; README gives 2.92e7 for steel.
  // Tolerance: the quoted figures have 3 significant digits.
  CHECK(*plexi.elastic_constant_m2_s2() == Approx(3.04e6).epsilon(5e-3));
  CHECK(*steel.elastic_constant_m2_s2() == Approx(2.92e7).epsilon(5e-3));
}

TEST_CASE("every shipped row is valid, sourced and plausible for its category") {
  const MaterialDatabase db;
  const auto all = db.all();
  // materials_db/README.md: "bringing the table to 76 rows".
  REQUIRE(all.size() == 76);
  // Plausibility ranges per category, from the table in materials_db/README.md ("Each category was
  // checked against a plausible range"). {Y min, Y max, rho min, rho max}; 0 = no bound.
  const std::map<std::string, std::array<double, 4>> ranges{{"metal", {1e10, 7e11, 1500, 20000}},
                                                            {"polymer", {1e8, 2e10, 800, 2500}},
                                                            {"elastomer", {1e5, 1e8, 800, 2000}},
                                                            {"glass", {4e10, 6e11, 0, 0}},
                                                            {"ceramic", {4e10, 6e11, 0, 0}},
                                                            {"mineral", {1e10, 1.5e11, 2000, 3500}},
                                                            {"wood", {5e9, 2e10, 300, 1000}},
                                                            {"ice", {5e9, 1.2e10, 900, 940}},
                                                            {"other", {0, 0, 0, 0}}};
  std::set<std::string> names;
  int unknown_poisson = 0;
  for (const auto& m : all) {
    INFO(m.name);
    CHECK_NOTHROW(m.validate());
    CHECK(m.origin == MaterialOrigin::shipped);
    CHECK(m.youngs_modulus_pa > 0.0);
    CHECK(m.density_kg_m3 > 0.0);
    if (m.poisson_ratio) {
      CHECK(*m.poisson_ratio > -1.0);
      CHECK(*m.poisson_ratio < 0.5);
    } else {
      ++unknown_poisson;
    }
    if (m.damping_s) CHECK((*m.damping_s >= 0.0 && !m.damping_source.empty()));
    if (m.friction) CHECK((*m.friction >= 0.0 && !m.friction_source.empty()));
    if (m.surface_energy_j_m2) CHECK(!m.surface_energy_source.empty());
    if (m.restitution) CHECK(!m.restitution_source.empty());
    CHECK(!m.source.empty());
    REQUIRE(ranges.count(m.category) == 1);
    const auto& r = ranges.at(m.category);
    if (r[1] > 0) {
      CHECK(m.youngs_modulus_pa >= r[0]);
      CHECK(m.youngs_modulus_pa <= r[1]);
    }
    if (r[3] > 0) {
      CHECK(m.density_kg_m3 >= r[2]);
      CHECK(m.density_kg_m3 <= r[3]);
    }
    CHECK(names.insert(m.name).second);
  }
  // README: nu is NULL for reaction-bonded SiC, PLA, cellulose acetate and the seven woods.
  CHECK(unknown_poisson == 10);
  // materials_db/README.md: A only from a fit to materials_db/restitution.csv (damping_fits.csv),
  // surface energies and yield strengths from their own files, each with its provenance tag.
  for (const auto& m : all) {
    if (m.damping_s) CHECK(m.damping_source.find("fit") != std::string::npos);
    if (m.surface_energy_j_m2) CHECK(m.surface_energy_source.substr(0, 1) == "[");
    if (m.yield_strength_pa) CHECK(m.yield_strength_source.substr(0, 1) == "[");
  }
}

TEST_CASE("lookup by name or alias ignores case, unknown names get suggestions") {
  const MaterialDatabase db;
  CHECK(db.find("STEEL")->name == "steel");
  CHECK(db.find("PlExIgLaSs")->name == "plexiglass");
  // Aliases from materials.csv: "304;SS304;1.4301;18-8 stainless steel" and "...;100Cr6".
  CHECK(db.find("ss304")->name == "AISI 304 stainless steel");
  CHECK(db.find("100CR6")->name == "AISI 52100 chrome steel");
  CHECK_FALSE(db.find("unobtainium"));
  CHECK_FALSE(db.find("ste"));  // no prefix matching
  CHECK_THROWS_WITH(db.get("stel"), Catch::Contains("unknown material 'stel'") && Catch::Contains("'steel'"));
  CHECK_THROWS_AS(db.get("unobtainium"), InputError);
}

TEST_CASE("to_elastic needs a Poisson ratio") {
  const MaterialDatabase db;
  const ElasticMaterial e = db.get("steel").to_elastic();
  CHECK(e.youngs_modulus_pa == 2.06e11);
  CHECK(e.poisson_ratio == 0.29);
  CHECK(e.density_kg_m3 == 7700.0);
  CHECK_FALSE(e.damping_s);
  MaterialFilter wood;
  wood.category = "wood";
  const auto woods = db.list(wood);
  REQUIRE(!woods.empty());
  CHECK_THROWS_AS(woods.front().to_elastic(), InputError);
  CHECK_THROWS_WITH(woods.front().to_elastic(), Catch::Contains("no Poisson ratio"));
}

TEST_CASE("filters by category and property ranges") {
  const MaterialDatabase db;
  MaterialFilter f;
  f.category = "polymer";
  const auto polymers = db.list(f);
  CHECK(polymers.size() >= 10);
  for (const auto& m : polymers) CHECK(m.category == "polymer");
  MaterialFilter stiff;
  stiff.youngs_modulus_pa.min = 3e11;
  for (const auto& m : db.list(stiff)) CHECK(m.youngs_modulus_pa >= 3e11);
  CHECK(!db.list(stiff).empty());
  MaterialFilter k;
  k.elastic_constant_m2_s2 = {2e6, 4e6};
  const auto ks = db.list(k);
  CHECK(std::any_of(ks.begin(), ks.end(), [](const Material& m) { return m.name == "plexiglass"; }));
  for (const auto& m : ks) CHECK(m.poisson_ratio);  // unknown nu never matches a K range
  MaterialFilter bad;
  bad.category = "metl";
  CHECK_THROWS_WITH(db.list(bad), Catch::Contains("category = 'metl'"));
  MaterialFilter empty;
  empty.density_kg_m3 = {2000, 1000};
  CHECK_THROWS_AS(db.list(empty), InputError);
}

TEST_CASE("search by elastic constant finds plexiglass for the paper's target") {
  const MaterialDatabase db;
  // docs/model.md §1: steel scaled by alpha = 0.1 needs K' ~ 0.29e7 m^2/s^2 (2.92e7 * 0.1).
  const double target = 2.92e6;
  const auto matches = db.search_by_elastic_constant(target, std::nullopt, 5);
  REQUIRE(matches.size() == 5);
  for (std::size_t i = 1; i < matches.size(); ++i) {
    CHECK(std::abs(matches[i - 1].log_ratio) <= std::abs(matches[i].log_ratio));
  }
  const auto plexi = std::find_if(matches.begin(), matches.end(),
                                  [](const ElasticMatch& m) { return m.material.name == "plexiglass"; });
  REQUIRE(plexi != matches.end());
  // Independent computation: K = 3.2e9 / (1200 (1 - 0.35^2)) = 3.03894e6 m^2/s^2, +4.07 %.
  const double k = 3.2e9 / (1200.0 * (1.0 - 0.35 * 0.35));
  CHECK(plexi->elastic_constant_m2_s2 == Approx(k).epsilon(1e-14));
  CHECK(plexi->log_ratio == Approx(std::log(k / target)).epsilon(1e-12));
  CHECK(plexi->mismatch_percent == Approx(100.0 * (k / target - 1.0)).epsilon(1e-12));
  CHECK(plexi->mismatch_percent == Approx(4.07).margin(0.01));

  // Tolerance: within a factor 1.05 either way.
  for (const auto& m : db.search_by_elastic_constant(target, 0.05, 100)) {
    CHECK(std::abs(m.log_ratio) <= std::log(1.05) + 1e-15);
  }
  CHECK_THROWS_AS(db.search_by_elastic_constant(-1.0), InputError);
  CHECK_THROWS_AS(db.search_by_elastic_constant(target, 0.0), InputError);
  CHECK_THROWS_AS(db.search_by_elastic_constant(target, std::nullopt, 0), InputError);
}

TEST_CASE("user database: add, find with origin user, WAL mode, schema version") {
  TempDir dir;
  const std::string path = dir.file("user.db");
  {
    MaterialDatabase db = user_db(path);
    CHECK_FALSE(db.has_user_db());
    Material m = sample("my PMMA");
    m.aliases = {"myacrylic"};
    m.restitution = MeasuredRestitution{0.8, 1.0, std::nullopt};
    m.restitution_source = "own drop test";
    db.add(m);
    CHECK(db.has_user_db());
    const auto found = db.find("MYACRYLIC");
    REQUIRE(found);
    CHECK(found->name == "my PMMA");
    CHECK(found->origin == MaterialOrigin::user);
    CHECK(found->restitution->value == 0.8);
    CHECK(*found->restitution->speed_m_s == 1.0);
    CHECK_FALSE(found->restitution->radius_m);
    CHECK(db.all().size() == 77);
  }
  // Persisted; WAL mode and the schema version are recorded in the file.
  CHECK(user_db(path).get("my pmma").origin == MaterialOrigin::user);
  detail::Connection raw(path, SQLITE_OPEN_READONLY, "check");
  detail::Statement mode(raw, "PRAGMA journal_mode");
  REQUIRE(mode.step("journal_mode"));
  CHECK(mode.column_text(0) == "wal");
  detail::Statement version(raw, "SELECT value FROM meta WHERE key = 'schema_version'");
  REQUIRE(version.step("version"));
  CHECK(version.column_text(0) == std::to_string(MaterialDatabase::kSchemaVersion));
}

TEST_CASE("user database: duplicates are refused, ignoring case, against shipped and user rows") {
  TempDir dir;
  MaterialDatabase db = user_db(dir.file("user.db"));
  CHECK_THROWS_WITH(db.add(sample("Steel")),
                    Catch::Contains("duplicate name 'Steel'") && Catch::Contains("shipped material 'steel'"));
  Material alias_clash = sample("fresh");
  alias_clash.aliases = {"SS304"};
  CHECK_THROWS_WITH(db.add(alias_clash), Catch::Contains("duplicate alias 'SS304'"));
  db.add(sample("mine"));
  CHECK_THROWS_AS(db.add(sample("MINE")), InputError);
  Material name_is_alias = sample("100cr6");
  CHECK_THROWS_AS(db.add(name_is_alias), InputError);
  CHECK(user_count(db) == 1);
}

TEST_CASE("set_user_damping updates a user row in place and refuses shipped and unknown rows") {
  TempDir dir;
  const std::string path = dir.file("user.db");
  MaterialDatabase db = user_db(path);
  Material m = sample("my PMMA");
  m.aliases = {"pmma-1"};
  db.add(m);
  const Material updated = db.set_user_damping("PMMA-1", 3.5e-6, "fit-damping of drops.csv (5 points)");
  CHECK(updated.name == "my PMMA");
  CHECK(updated.damping_s == 3.5e-6);
  // A second connection sees the committed row.
  const Material stored = user_db(path).get("my pmma");
  CHECK(stored.damping_s == 3.5e-6);
  CHECK(stored.damping_source == "fit-damping of drops.csv (5 points)");
  CHECK(stored.youngs_modulus_pa == 3.1e9);
  CHECK_THROWS_WITH(db.set_user_damping("steel", 1e-6, "x"),
                    Catch::Contains("'steel' is a shipped material, which is read-only"));
  CHECK_FALSE(db.get("steel").damping_s);
  CHECK_THROWS_AS(db.set_user_damping("no such thing", 1e-6, "x"), InputError);
  // The row's own rules hold: a value needs its source, A >= 0.
  CHECK_THROWS_WITH(db.set_user_damping("my PMMA", 1e-6, ""), Catch::Contains("damping_source"));
  CHECK_THROWS_WITH(db.set_user_damping("my PMMA", -1.0, "x"), Catch::Contains("damping_s"));
  CHECK(user_db(path).get("my PMMA").damping_s == 3.5e-6);
}

TEST_CASE("user database: names with quotes and SQL fragments are stored and found literally") {
  TempDir dir;
  MaterialDatabase db = user_db(dir.file("user.db"));
  const std::string hostile = "Robert'); DROP TABLE materials;--";
  const std::string quoted = "5\" \"ball\", 'x' % _ ;";
  db.add(sample(hostile));
  db.add(sample(quoted));
  CHECK(db.get(hostile).name == hostile);
  CHECK(db.get(quoted).name == quoted);
  CHECK_FALSE(db.find("5% ball"));  // '%' and '_' are not wildcards
  CHECK(db.all().size() == 78);     // the table is still there, and the shipped rows too
  CHECK(db.get("steel").origin == MaterialOrigin::shipped);
}

TEST_CASE("import is all-or-nothing and names the row and the field") {
  TempDir dir;
  const std::string path = dir.file("user.db");
  MaterialDatabase db = user_db(path);
  const std::string header = "name,category,youngs_modulus_pa,poisson_ratio,density_kg_m3,source\n";
  const std::string bad = dir.write("bad.csv", header +
                                                   "first,metal,1e11,0.3,7000,sheet\n"
                                                   "second,metal,1e11,0.7,7000,sheet\n"
                                                   "third,metal,1e11,0.3,7000,sheet\n");
  CHECK_THROWS_WITH(db.import_file(bad), Catch::Contains("row 2 (line 3)") && Catch::Contains("poisson_ratio = 0.7"));
  CHECK_FALSE(db.find("first"));
  // A row that clashes only at insert time (duplicate of a shipped name) rolls back the rest.
  const std::string clash = dir.write("clash.csv", header +
                                                       "first,metal,1e11,0.3,7000,sheet\n"
                                                       "STEEL,metal,1e11,0.3,7000,sheet\n");
  CHECK_THROWS_WITH(db.import_file(clash), Catch::Contains("row 2") && Catch::Contains("duplicate name"));
  CHECK_FALSE(db.find("first"));
  const std::string dup = dir.write("dup.csv", header + "twin,metal,1e11,0.3,7000,a\nTWIN,metal,1e11,0.3,7000,b\n");
  CHECK_THROWS_WITH(db.import_file(dup), Catch::Contains("row 2"));
  CHECK(user_count(db) == 0);
  const std::string missing_field = dir.write("short.csv", header + "short,metal,1e11,0.3,7000\n");
  CHECK_THROWS_WITH(db.import_file(missing_field), Catch::Contains("row 1 (line 2)") && Catch::Contains("5 fields"));
  const std::string not_number = dir.write("nan.csv", header + "nan,metal,1e11x,0.3,7000,a\n");
  CHECK_THROWS_WITH(db.import_file(not_number), Catch::Contains("youngs_modulus_pa = '1e11x'"));
  const std::string unknown_col = dir.write("col.csv", "name,colour\nx,red\n");
  CHECK_THROWS_WITH(db.import_file(unknown_col), Catch::Contains("unknown column 'colour'"));
  const std::string json_bad =
      dir.write("bad.json",
                R"({"materials": [{"name": "j1", "category": "metal", "youngs_modulus_pa": 1e11, "density_kg_m3": 7000,
          "source": "s"}, {"name": "j2", "category": "metal", "youngs_modulus_pa": 1e11, "density_kg_m3": -1,
          "source": "s"}]})");
  CHECK_THROWS_WITH(db.import_file(json_bad),
                    Catch::Contains("row 2 (/materials/1)") && Catch::Contains("density_kg_m3"));
  const std::string json_key = dir.write("key.json", R"([{"name": "j", "colour": "red"}])");
  CHECK_THROWS_WITH(db.import_file(json_key), Catch::Contains("unknown key 'colour'") && Catch::Contains("/0/colour"));
  CHECK(user_count(db) == 0);

  const std::string good = dir.write("good.csv", header +
                                                     "first,metal,1e11,0.3,7000,\"sheet, p. 3\"\n"
                                                     "second,wood,1e10,,700,sheet\n");
  CHECK(db.import_file(good) == 2);
  CHECK(db.get("first").source == "sheet, p. 3");
  CHECK_FALSE(db.get("second").poisson_ratio);
}

TEST_CASE("CSV and JSON export read back to the same rows (RFC 4180 quoting)") {
  Material m = sample("quote \" comma , newline");
  m.aliases = {"a one", "b-two"};
  m.damping_s = 2e-5;
  m.damping_source = "fit, \"quoted\"";
  m.friction = 0.4;
  m.friction_source = "table";
  m.surface_energy_j_m2 = 0.05;
  m.surface_energy_source = "paper";
  m.restitution = MeasuredRestitution{0.9, 0.5, 0.01};
  m.restitution_source = "drop";
  m.notes = "line one\nline two";
  m.poisson_ratio.reset();
  auto same = [&](const Material& r) {
    CHECK(r.name == m.name);
    CHECK(r.aliases == m.aliases);
    CHECK(r.youngs_modulus_pa == m.youngs_modulus_pa);
    CHECK_FALSE(r.poisson_ratio);
    CHECK(*r.damping_s == *m.damping_s);
    CHECK(r.damping_source == m.damping_source);
    CHECK(*r.friction == 0.4);
    CHECK(*r.surface_energy_j_m2 == 0.05);
    CHECK(r.restitution->value == 0.9);
    CHECK(*r.restitution->speed_m_s == 0.5);
    CHECK(*r.restitution->radius_m == 0.01);
    CHECK(r.notes == m.notes);
  };
  const auto from_csv = parse_materials_csv(materials_to_csv({m}), "x.csv");
  REQUIRE(from_csv.size() == 1);
  same(from_csv[0]);
  const auto from_json = parse_materials_json(materials_to_json({m}), "x.json");
  REQUIRE(from_json.size() == 1);
  same(from_json[0]);
  // CRLF line ends and a doubled quote, as RFC 4180 writes them.
  const auto crlf = parse_materials_csv(
      "name,category,youngs_modulus_pa,density_kg_m3,source\r\n\"a \"\"b\"\"\",metal,1e11,7000,\"s, t\"\r\n",
      "crlf.csv");
  REQUIRE(crlf.size() == 1);
  CHECK(crlf[0].name == "a \"b\"");
  CHECK(crlf[0].source == "s, t");
  CHECK_THROWS_WITH(parse_materials_csv("name\n\"open", "u.csv"), Catch::Contains("u.csv line 2"));
  // The shipped table survives its own export.
  const MaterialDatabase db;
  CHECK(parse_materials_csv(materials_to_csv(db.all()), "shipped.csv").size() == 76);
}

TEST_CASE("a user database from a newer schema version is refused") {
  TempDir dir;
  const std::string path = dir.file("user.db");
  user_db(path).add(sample("x"));
  {
    detail::Connection raw(path, SQLITE_OPEN_READWRITE, "raw");
    raw.exec("UPDATE meta SET value = '3' WHERE key = 'schema_version'", "bump");
  }
  CHECK_THROWS_AS(user_db(path), DatabaseError);
  CHECK_THROWS_WITH(user_db(path), Catch::Contains("schema version 3, newer than this grainscale supports (2)"));
}

TEST_CASE("a corrupt or foreign user database is a DatabaseError, and the shipped data stays usable") {
  TempDir dir;
  std::string garbage(8192, '\0');
  for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<char>((i * 7919u + 13u) % 251u);
  const std::string corrupt = dir.write("corrupt.db", garbage);
  CHECK_THROWS_AS(user_db(corrupt), DatabaseError);
  CHECK_THROWS_WITH(user_db(corrupt), Catch::Contains("not an SQLite database"));
  const std::string foreign = dir.file("foreign.db");
  {
    detail::Connection raw(foreign, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, "raw");
    raw.exec("CREATE TABLE t (x)", "create");
  }
  CHECK_THROWS_WITH(user_db(foreign), Catch::Contains("not a grainscale materials database"));
  CHECK(MaterialDatabase().get("steel").youngs_modulus_pa == 2.06e11);
  // The garbage file is untouched.
  std::ifstream in(corrupt, std::ios::binary);
  const std::string after((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(after == garbage);
}

TEST_CASE("a locked user database fails after the busy timeout and leaves no partial write") {
  TempDir dir;
  const std::string path = dir.file("user.db");
  user_db(path).add(sample("before"));
  detail::Connection other(path, SQLITE_OPEN_READWRITE, "other connection");
  other.exec("BEGIN IMMEDIATE; INSERT INTO meta VALUES ('lock', 'held');", "take the write lock");
  MaterialDatabase db = user_db(path, 100);
  CHECK(db.get("before").origin == MaterialOrigin::user);  // WAL: reads go on during the write
  CHECK_THROWS_AS(db.add(sample("during")), DatabaseError);
  CHECK_THROWS_WITH(db.add(sample("during")), Catch::Contains("database is locked"));
  other.exec("ROLLBACK", "release");
  db.add(sample("after"));
  CHECK_FALSE(db.find("during"));
  CHECK(user_count(db) == 2);
}

TEST_CASE("a user database in a missing directory cannot be created unless asked to") {
  TempDir dir;
  MaterialDatabaseOptions o;
  o.user_db_path = dir.file("no/such/dir/user.db");
  MaterialDatabase db(o);  // reading: nothing there, not an error
  CHECK(db.get("steel").origin == MaterialOrigin::shipped);
  CHECK_THROWS_AS(db.add(sample("x")), DatabaseError);
  CHECK_THROWS_WITH(db.add(sample("x")), Catch::Contains("does not exist"));
  o.create_parent_directories = true;
  MaterialDatabase created(o);
  created.add(sample("x"));
  CHECK(std::filesystem::exists(*o.user_db_path));
  // Without a user path, writes are bad input.
  CHECK_THROWS_AS(MaterialDatabase().add(sample("x")), InputError);
  MaterialDatabaseOptions bad;
  bad.busy_timeout_ms = -1;
  CHECK_THROWS_WITH(MaterialDatabase(bad), Catch::Contains("busy_timeout_ms = -1"));
}

TEST_CASE("a read-only user database refuses writes clearly") {
  if (::geteuid() == 0) {
    GRAINSCALE_SKIP("running as root: file permissions are not enforced; test_materials_cli covers this with setpriv");
  }
  TempDir dir;
  const std::string path = dir.file("user.db");
  user_db(path).add(sample("x"));
  std::filesystem::permissions(path, std::filesystem::perms::owner_read);
  MaterialDatabase db = user_db(path);
  CHECK(db.get("x").origin == MaterialOrigin::user);
  CHECK_THROWS_AS(db.add(sample("y")), DatabaseError);
  CHECK_THROWS_WITH(db.add(sample("y")), Catch::Contains("read-only"));
}

TEST_CASE("default user database path: flag, then GRAINSCALE_DB, then XDG, then HOME") {
  CHECK(*default_user_db_path(std::string("/a/b.db")) == "/a/b.db");
  std::map<std::string, std::optional<std::string>> saved;
  for (const char* name : {"GRAINSCALE_DB", "XDG_DATA_HOME", "HOME"}) {
    const char* v = std::getenv(name);
    saved[name] = v ? std::optional<std::string>(v) : std::nullopt;
  }
  ::setenv("GRAINSCALE_DB", "/env/x.db", 1);
  CHECK(*default_user_db_path() == "/env/x.db");
  CHECK_FALSE(is_default_user_db_location());
  ::unsetenv("GRAINSCALE_DB");
  ::setenv("XDG_DATA_HOME", "/xdg", 1);
  CHECK(*default_user_db_path() == "/xdg/grainscale/materials.db");
  CHECK(is_default_user_db_location());
  ::unsetenv("XDG_DATA_HOME");
  ::setenv("HOME", "/home/u", 1);
  CHECK(*default_user_db_path() == "/home/u/.local/share/grainscale/materials.db");
  for (const auto& [name, value] : saved) {
    if (value) {
      ::setenv(name.c_str(), value->c_str(), 1);
    } else {
      ::unsetenv(name.c_str());
    }
  }
}

// Found by fuzzing (tests/fuzz/fuzz_materials.cpp; docs/ROBUSTNESS.md).
TEST_CASE("imports reject text that is not UTF-8 and JSON numbers that overflow, naming the field") {
  // A Latin-1 'ö' (0xF6) in a CSV used to be stored, and then broke every JSON export of the
  // database with an internal error.
  const std::string latin1 = "name,category,youngs_modulus_pa,density_kg_m3,source\nPMMA,polymer,3e9,1190,P\xf6schel\n";
  CHECK_THROWS_AS(parse_materials_csv(latin1, "f.csv"), InputError);
  CHECK_THROWS_WITH(parse_materials_csv(latin1, "f.csv"),
                    Catch::Contains("f.csv row 1") &&
                        Catch::Contains("source is not valid UTF-8 (byte 0xF6 at offset 1)"));
  Material m = sample("ok");
  m.notes = "\xed\xa0\x80";  // an encoded UTF-16 surrogate: not UTF-8 either
  CHECK_THROWS_WITH(m.validate(), Catch::Contains("notes is not valid UTF-8"));
  m.notes = "Pöschel, Saluëña — 1e-5 s, ±5 %";  // real UTF-8 passes
  CHECK_NOTHROW(m.validate());
  // 9e999 overflows a double: an InputError, not nlohmann's out_of_range (exit 1, "internal error").
  const std::string overflow =
      R"([{"name":"x","category":"polymer","youngs_modulus_pa":9e999,"density_kg_m3":1190,"source":"s"}])";
  CHECK_THROWS_AS(parse_materials_json(overflow, "f.json"), InputError);
  CHECK_THROWS_WITH(parse_materials_json(overflow, "f.json"),
                    Catch::Contains("f.json: not valid JSON: number overflow"));
}
