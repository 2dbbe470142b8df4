// Golden tests of `grainscale materials` and `grainscale collide --material`: run the real binary
// (GRAINSCALE_CLI) in a scratch directory, with the user's own databases kept out of reach
// (GRAINSCALE_DB unset, XDG_DATA_HOME pointing into the scratch directory).
#include <catch2/catch.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sqlite_handles.hpp"
#include "cli_runner.hpp"
#include "temp_dir.hpp"

using grainscale::test::TempDir;
using nlohmann::json;

namespace {

using Run = grainscale::test::CliRun;
using grainscale::test::slurp;
std::string q(const std::string& s) { return grainscale::test::shell_quote(s); }

Run run_in(const TempDir& dir, const std::string& args, const std::string& cwd = "", const std::string& prefix = "") {
  return grainscale::test::run_cli_in(dir, args, cwd, prefix);
}

const char* kAddArgs = " --category polymer --youngs 3.1e9 --poisson 0.37 --density 1190 --source 'test fixture'";

std::size_t user_rows(const TempDir& dir, const std::string& db) {
  const Run r = run_in(dir, "materials --db " + q(db) + " list --origin user --json");
  REQUIRE(r.exit_code == 0);
  return json::parse(r.out).at("count").get<std::size_t>();
}

}  // namespace

TEST_CASE("materials list --json works from any directory and every row has a source") {
  TempDir dir;
  const Run r = run_in(dir, "materials list --json", "/");
  REQUIRE(r.exit_code == 0);
  const json doc = json::parse(r.out);
  CHECK(doc.at("count").get<int>() == 76);  // materials_db/materials.csv has 76 rows
  REQUIRE(doc.at("materials").size() >= 70);
  for (const auto& m : doc.at("materials")) {
    INFO(m.at("name"));
    CHECK(m.at("source").is_string());
    CHECK(!m.at("source").get<std::string>().empty());
    CHECK(m.at("origin") == "shipped");
    for (const char* key : {"name", "category", "youngs_modulus_pa", "poisson_ratio", "density_kg_m3",
                            "elastic_constant_m2_s2", "damping_s", "friction", "surface_energy_j_m2", "restitution"}) {
      CHECK(m.contains(key));
    }
    if (!m.at("restitution").is_null()) {
      CHECK(m.at("restitution").contains("value"));
      CHECK(m.at("restitution").contains("speed_m_s"));
      CHECK(m.at("restitution").contains("radius_m"));
    }
  }
  const Run table = run_in(dir, "materials list --category glass");
  CHECK(table.exit_code == 0);
  CHECK(table.out.find("glass") != std::string::npos);
  CHECK(table.out.find("polymer") == std::string::npos);
}

TEST_CASE("materials show prints the paper's numbers for steel and plexiglass") {
  TempDir dir;
  // Pöschel et al. 2001: steel Y = 20.6e10 Pa, nu = 0.29, rho = 7700; plexiglass 0.32e10, 0.35, 1200.
  const Run steel = run_in(dir, "materials show steel --json");
  REQUIRE(steel.exit_code == 0);
  const json s = json::parse(steel.out);
  CHECK(s.at("youngs_modulus_pa").get<double>() == 2.06e11);
  CHECK(s.at("poisson_ratio").get<double>() == 0.29);
  CHECK(s.at("density_kg_m3").get<double>() == 7700.0);
  const Run plexi = run_in(dir, "materials show PLEXIGLASS --json");
  REQUIRE(plexi.exit_code == 0);
  const json p = json::parse(plexi.out);
  CHECK(p.at("youngs_modulus_pa").get<double>() == 3.2e9);
  CHECK(p.at("poisson_ratio").get<double>() == 0.35);
  CHECK(p.at("density_kg_m3").get<double>() == 1200.0);
  CHECK(p.at("elastic_constant_m2_s2").get<double>() == Approx(3.2e9 / (1200 * (1 - 0.35 * 0.35))).epsilon(1e-14));
  const Run table = run_in(dir, "materials show steel");
  CHECK(table.exit_code == 0);
  CHECK(table.out.find("2.06e+11 Pa") != std::string::npos);
  CHECK(table.out.find("Kuchling") != std::string::npos);
  const Run unknown = run_in(dir, "materials show stel");
  CHECK(unknown.exit_code == 2);
  CHECK(unknown.err.find("did you mean 'steel'") != std::string::npos);
}

TEST_CASE("materials search --elastic-constant 2.92e6 lists plexiglass with +4.1 %") {
  TempDir dir;
  const Run r = run_in(dir, "materials search --elastic-constant 2.92e6 --top 5 --json");
  REQUIRE(r.exit_code == 0);
  const json doc = json::parse(r.out);
  bool found = false;
  for (const auto& m : doc.at("matches")) {
    if (m.at("name") != "plexiglass") continue;
    found = true;
    // K = 3.2e9/(1200 (1 - 0.35^2)) = 3.03894e6; 100 (K/2.92e6 - 1) = 4.07 %.
    CHECK(m.at("mismatch_percent").get<double>() == Approx(4.0734).margin(1e-3));
    CHECK(m.at("log_ratio").get<double>() == Approx(std::log(3.2e9 / (1200 * (1 - 0.35 * 0.35)) / 2.92e6)));
  }
  CHECK(found);
  CHECK(doc.at("skipped_unknown_poisson_ratio").size() == 10);
  const Run table = run_in(dir, "materials search --elastic-constant 2.92e6 --top 5");
  REQUIRE(table.exit_code == 0);
  const auto line_start = table.out.find("plexiglass");
  REQUIRE(line_start != std::string::npos);
  const std::string line = table.out.substr(line_start, table.out.find('\n', line_start) - line_start);
  CHECK(line.find("+4.1%") != std::string::npos);
  const Run bad = run_in(dir, "materials search --elastic-constant -3");
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("--elastic-constant = -3") != std::string::npos);
}

TEST_CASE("materials import of a file with one invalid row imports nothing and names row and field") {
  TempDir dir;
  const std::string db = dir.file("user.db");
  dir.write("bad.csv",
            "name,category,youngs_modulus_pa,poisson_ratio,density_kg_m3,source\n"
            "good,metal,1e11,0.3,7000,sheet\n"
            "bad,metal,1e11,0.3,-7000,sheet\n");
  const Run r = run_in(dir, "materials --db " + q(db) + " import bad.csv");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("row 2 (line 3)") != std::string::npos);
  CHECK(r.err.find("density_kg_m3 = -7000 kg/m^3 is out of range: must be a finite number > 0") != std::string::npos);
  CHECK(user_rows(dir, db) == 0);
  // Export -> import round trip through CSV and JSON.
  dir.write("good.csv",
            "name,category,youngs_modulus_pa,density_kg_m3,source\none,metal,1e11,7000,s\ntwo,wood,1e10,600,s\n");
  REQUIRE(run_in(dir, "materials --db " + q(db) + " import good.csv").exit_code == 0);
  CHECK(user_rows(dir, db) == 2);
  REQUIRE(run_in(dir, "materials --db " + q(db) + " export --origin user --format json --output out.json").exit_code ==
          0);
  REQUIRE(run_in(dir, "materials --db " + q(db) + " export --origin user --output out.csv").exit_code == 0);
  REQUIRE(run_in(dir, "materials --db other.db import out.json").exit_code == 0);
  CHECK(user_rows(dir, dir.file("other.db")) == 2);
  REQUIRE(run_in(dir, "materials --db third.db import out.csv").exit_code == 0);
  CHECK(user_rows(dir, dir.file("third.db")) == 2);
}

TEST_CASE("materials add stores hostile names literally and refuses duplicates") {
  TempDir dir;
  const std::string db = q(dir.file("user.db"));
  const std::string hostile = "Robert'); DROP TABLE materials;--";
  const Run add = run_in(dir, "materials add --db " + db + " --name " + q(hostile) + kAddArgs);
  REQUIRE(add.exit_code == 0);
  const Run show = run_in(dir, "materials show " + q(hostile) + " --db " + db + " --json");
  REQUIRE(show.exit_code == 0);
  CHECK(json::parse(show.out).at("name") == hostile);
  CHECK(json::parse(show.out).at("origin") == "user");
  const Run list = run_in(dir, "materials list --json --db " + db);
  CHECK(json::parse(list.out).at("count") == 77);
  const Run dup =
      run_in(dir, "materials add --db " + db + " --name " + q("robert'); drop table materials;--") + kAddArgs);
  CHECK(dup.exit_code == 2);
  CHECK(dup.err.find("duplicate name") != std::string::npos);
  const Run shipped_dup = run_in(dir, "materials add --db " + db + " --name Plexiglass" + kAddArgs);
  CHECK(shipped_dup.exit_code == 2);
  CHECK(shipped_dup.err.find("already used by the shipped material 'plexiglass'") != std::string::npos);
  const Run bad = run_in(dir, "materials add --db " + db +
                                  " --name x --category polymer --youngs 1e9 --poisson 0.5 "
                                  "--density 1000 --source s");
  CHECK(bad.exit_code == 2);
  CHECK(bad.err.find("--poisson = 0.5 is out of range: must lie in (-1, 0.5)") != std::string::npos);
}

TEST_CASE("a corrupt user database: reads warn and use the shipped data, writes fail with exit 1") {
  TempDir dir;
  std::string garbage(4096, '\0');
  for (std::size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<char>((i * 131u + 7u) % 256u);
  const std::string db = q(dir.write("corrupt.db", garbage));
  const Run show = run_in(dir, "materials --db " + db + " show steel --json");
  CHECK(show.exit_code == 0);
  CHECK(json::parse(show.out).at("youngs_modulus_pa").get<double>() == 2.06e11);
  CHECK(show.err.find("warning") != std::string::npos);
  CHECK(show.err.find("not an SQLite database") != std::string::npos);
  const Run add = run_in(dir, "materials --db " + db + " add --name x" + kAddArgs);
  CHECK(add.exit_code == 1);
  CHECK(add.err.find("file is not a database") != std::string::npos);
  CHECK(slurp(dir.file("corrupt.db")) == garbage);
}

TEST_CASE("a user database of a newer schema version is refused for writes, ignored for reads") {
  TempDir dir;
  const std::string path = dir.file("user.db");
  REQUIRE(run_in(dir, "materials --db " + q(path) + " add --name x" + kAddArgs).exit_code == 0);
  {
    grainscale::detail::Connection raw(path, SQLITE_OPEN_READWRITE, "raw");
    raw.exec("UPDATE meta SET value = '7' WHERE key = 'schema_version'", "bump");
  }
  const Run add = run_in(dir, "materials --db " + q(path) + " add --name y" + kAddArgs);
  CHECK(add.exit_code == 1);
  CHECK(add.err.find("schema version 7, newer than this grainscale supports (2)") != std::string::npos);
  const Run show = run_in(dir, "materials --db " + q(path) + " show steel");
  CHECK(show.exit_code == 0);
  CHECK(show.err.find("schema version 7") != std::string::npos);
}

TEST_CASE("a user database in a missing directory gives exit 1 for writes") {
  TempDir dir;
  const std::string db = q(dir.file("missing/dir/user.db"));
  const Run add = run_in(dir, "materials --db " + db + " add --name x" + kAddArgs);
  CHECK(add.exit_code == 1);
  CHECK(add.err.find("does not exist") != std::string::npos);
  const Run show = run_in(dir, "materials --db " + db + " show steel");
  CHECK(show.exit_code == 0);
  // The default location (XDG) is created on first write.
  REQUIRE(run_in(dir, "materials add --name x" + std::string(kAddArgs)).exit_code == 0);
  CHECK(std::filesystem::exists(dir.file("xdg/grainscale/materials.db")));
}

TEST_CASE("a locked user database: writes fail after the busy timeout with exit 1, reads go on") {
  TempDir dir;
  const std::string path = dir.file("user.db");
  REQUIRE(run_in(dir, "materials --db " + q(path) + " add --name before" + kAddArgs).exit_code == 0);
  grainscale::detail::Connection other(path, SQLITE_OPEN_READWRITE, "other");
  other.exec("BEGIN IMMEDIATE; INSERT INTO meta VALUES ('lock', 'held');", "lock");
  const Run add = run_in(dir, "materials --db " + q(path) + " --busy-timeout-ms 200 add --name during" + kAddArgs);
  CHECK(add.exit_code == 1);
  CHECK(add.err.find("database is locked") != std::string::npos);
  const Run show = run_in(dir, "materials --db " + q(path) + " show before");
  CHECK(show.exit_code == 0);
  other.exec("ROLLBACK", "unlock");
  CHECK(user_rows(dir, path) == 1);
}

TEST_CASE("a read-only user database: writes fail with exit 1, the shipped data stays usable") {
  TempDir dir;
  const std::string path = dir.file("user.db");
  REQUIRE(run_in(dir, "materials --db " + q(path) + " add --name before" + kAddArgs).exit_code == 0);
  std::filesystem::permissions(path, std::filesystem::perms::owner_read | std::filesystem::perms::group_read |
                                         std::filesystem::perms::others_read);
  std::string prefix;
  if (::geteuid() == 0) {
    // root ignores file permissions: run the CLI as 'nobody', who can read but not write here.
    std::filesystem::permissions(dir.path(), std::filesystem::perms::owner_all | std::filesystem::perms::group_read |
                                                 std::filesystem::perms::group_exec |
                                                 std::filesystem::perms::others_read |
                                                 std::filesystem::perms::others_exec);
    prefix = "setpriv --reuid=65534 --regid=65534 --clear-groups";
  }
  const Run add = run_in(dir, "materials --db " + q(path) + " add --name after" + kAddArgs, "", prefix);
  CHECK(add.exit_code == 1);
  INFO(add.err);
  CHECK((add.err.find("read-only") != std::string::npos || add.err.find("permissions") != std::string::npos));
  const Run show = run_in(dir, "materials --db " + q(path) + " show steel", "", prefix);
  CHECK(show.exit_code == 0);
  CHECK(show.out.find("2.06e+11") != std::string::npos);
  CHECK(user_rows(dir, path) == 1);
}

TEST_CASE("two processes adding 50 materials each to one user database lose no row") {
  TempDir dir;
  const std::string db = q(dir.file("user.db"));
  const std::string script = "cd " + q(dir.path().string()) + " && for p in a b; do ( for i in $(seq 1 50); do " +
                             q(GRAINSCALE_CLI) + " materials --db " + db + " add --name \"concurrent $p $i\"" +
                             kAddArgs + " >/dev/null 2>>errors.txt || echo \"$p $i\" >>failed.txt; done ) & done; wait";
  REQUIRE(std::system(script.c_str()) == 0);
  INFO(slurp(dir.file("errors.txt")));
  CHECK(slurp(dir.file("failed.txt")).empty());
  CHECK(user_rows(dir, dir.file("user.db")) == 100);
}

TEST_CASE("collide --material steel equals the explicit flags") {
  TempDir dir;
  const Run by_name = run_in(dir, "collide --material steel --radius 0.1 --speed 1 --damping 2e-5 --json");
  const Run by_flags =
      run_in(dir,
             "collide --youngs 2.06e11 --poisson 0.29 --density 7700 --damping 2e-5 --radius 0.1 --speed 1 --json");
  REQUIRE(by_name.exit_code == 0);
  REQUIRE(by_flags.exit_code == 0);
  CHECK(by_name.out == by_flags.out);
  // Explicit flags override the material; body 2 from --material2.
  const Run override_y =
      run_in(dir, "collide --material steel --youngs 1e11 --radius 0.1 --speed 1 --damping 0 --json");
  const Run explicit_y =
      run_in(dir, "collide --youngs 1e11 --poisson 0.29 --density 7700 --damping 0 --radius 0.1 --speed 1 --json");
  CHECK(override_y.out == explicit_y.out);
  const Run pair =
      run_in(dir, "collide --material steel --material2 plexiglass --radius 0.1 --speed 1 --damping 2e-5 --json");
  const Run pair_flags = run_in(dir,
                                "collide --youngs 2.06e11 --poisson 0.29 --density 7700 --youngs2 3.2e9 "
                                "--poisson2 0.35 --density2 1200 --radius 0.1 --speed 1 --damping 2e-5 --json "
                                "--yield-strength2 6.35e7");  // plexiglass's, materials_db/yield_strength.csv
  CHECK(pair.out == pair_flags.out);
  // The shipped steel has no A: without --damping the existing error applies.
  const Run no_damping = run_in(dir, "collide --material steel --radius 0.1 --speed 1");
  CHECK(no_damping.exit_code == 2);
  CHECK(no_damping.err.find("--damping is required") != std::string::npos);
  const Run unknown = run_in(dir, "collide --material unobtainium --radius 0.1 --speed 1 --damping 0");
  CHECK(unknown.exit_code == 2);
  CHECK(unknown.err.find("unknown material 'unobtainium'") != std::string::npos);
}

TEST_CASE("every materials verb has help text") {
  TempDir dir;
  for (const std::string verb : {"materials", "materials list", "materials show", "materials search", "materials add",
                                 "materials import", "materials export", "collide"}) {
    INFO(verb);
    const Run r = run_in(dir, verb + " --help");
    CHECK(r.exit_code == 0);
    CHECK(r.out.find("Usage") != std::string::npos);
  }
  CHECK(run_in(dir, "materials add --help").out.find("--restitution-speed") != std::string::npos);
  CHECK(run_in(dir, "collide --help").out.find("--material2") != std::string::npos);
}

// ---- rows and files written by another tool (docs/ROBUSTNESS.md, "Database faults") -------------

namespace {

std::string user_db_with_one_row(const TempDir& dir, const std::string& name, const std::string& sql) {
  const std::string path = dir.file(name);
  REQUIRE(run_in(dir, "materials --db " + q(path) + " add --name x" + kAddArgs).exit_code == 0);
  grainscale::detail::Connection raw(path, SQLITE_OPEN_READWRITE, "raw");
  raw.exec(sql.c_str(), "another tool's write");
  return path;
}

}  // namespace

TEST_CASE("a user row whose Young's modulus another tool wrote as text fails every read naming the row and file") {
  TempDir dir;
  // SQLite keeps 'abc' as TEXT in a REAL column, and the CHECK (youngs_modulus_pa > 0) holds for text.
  const std::string path =
      user_db_with_one_row(dir, "text.db", "UPDATE materials SET youngs_modulus_pa = 'abc' WHERE name = 'x'");
  const std::string expected =
      "user database '" + path + "' row id 1 ('x'): youngs_modulus_pa = 'abc' is text, not a number";
  for (const std::string& verb : {"materials --db " + q(path) + " list --json", "materials --db " + q(path) + " show x",
                                  "materials --db " + q(path) + " export", "plan --db " + q(path),
                                  "collide --db " + q(path) + " --material x --radius 0.01 --speed 1"}) {
    INFO(verb);
    const Run r = run_in(dir, verb);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(expected) != std::string::npos);
    CHECK(r.out.empty());
  }
}

TEST_CASE("an inf row written by another tool: plan and export refuse it naming the row, export/import round trip") {
  TempDir dir;
  const std::string path =
      user_db_with_one_row(dir, "inf.db", "UPDATE materials SET youngs_modulus_pa = 1e999 WHERE name = 'x'");
  const std::string expected =
      "user database '" + path + "' row id 1 ('x'): youngs_modulus_pa = inf Pa is out of range";
  const Run plan = run_in(dir, "plan --db " + q(path));
  CHECK(plan.exit_code == 1);
  CHECK(plan.err.find(expected) != std::string::npos);
  const Run csv = run_in(dir, "materials --db " + q(path) + " export --origin user --output " + q(dir.file("out.csv")));
  CHECK(csv.exit_code == 1);
  CHECK(csv.err.find(expected) != std::string::npos);
  CHECK(!std::filesystem::exists(dir.file("out.csv")));

  // Once the row is fixed, what export writes, import takes (CSV and JSON), into a fresh database.
  {
    grainscale::detail::Connection raw(path, SQLITE_OPEN_READWRITE, "raw");
    raw.exec(
        "UPDATE materials SET youngs_modulus_pa = 2.5e9, notes = 'line one\nline two, \"quoted\"' "
        "WHERE name = 'x'",
        "fix");
  }
  for (const char* format : {"csv", "json"}) {
    INFO(format);
    const std::string file = dir.file(std::string("round.") + format),
                      fresh = dir.file(std::string("fresh_") + format + ".db");
    REQUIRE(
        run_in(dir, "materials --db " + q(path) + " export --origin user --format " + format + " --output " + q(file))
            .exit_code == 0);
    const Run import = run_in(dir, "materials --db " + q(fresh) + " import " + q(file));
    CHECK(import.exit_code == 0);
    CHECK(import.err.empty());
    const Run back = run_in(dir, "materials --db " + q(fresh) + " show x --json");
    REQUIRE(back.exit_code == 0);
    CHECK(json::parse(back.out).at("youngs_modulus_pa").get<double>() == 2.5e9);
    CHECK(json::parse(back.out).at("notes") == "line one\nline two, \"quoted\"");
  }
}

TEST_CASE("other rows another tool can write: a bad category, a restitution measurement as text") {
  TempDir dir;
  const std::string cat = user_db_with_one_row(
      dir, "cat.db", "PRAGMA ignore_check_constraints = 1; UPDATE materials SET category = 'cheese' WHERE name = 'x'");
  const Run a = run_in(dir, "materials --db " + q(cat) + " list");
  CHECK(a.exit_code == 1);
  CHECK(a.err.find("row id 1 ('x'): category = 'cheese' is not allowed") != std::string::npos);
  const std::string measured = user_db_with_one_row(
      dir, "measured.db",
      "PRAGMA ignore_check_constraints = 1; "
      "INSERT INTO restitution_measurements (material, counterpart_kind, restitution, source, provenance) "
      "VALUES ('x', 'same', 'high', 'a tool', '[V]')");
  const Run m = run_in(dir, "materials --db " + q(measured) + " show x");
  CHECK(m.exit_code == 1);
  CHECK(m.err.find("user database '" + measured +
                   "' row id 1: restitution measurement of 'x': restitution = 'high' is "
                   "text, not a number") != std::string::npos);
}

TEST_CASE("meta.schema_version is compared as text: 4294967297 is newer, not version 1, and never written to") {
  TempDir dir;
  for (const std::string value : {"4294967297", "3", "1.0", "01", "-1", ""}) {
    INFO(value);
    const std::string path =
        user_db_with_one_row(dir, "v" + std::to_string(value.size()) + value + ".db",
                             "UPDATE meta SET value = '" + value + "' WHERE key = 'schema_version'");
    const bool digits = value == "4294967297" || value == "3";
    const std::string expected =
        digits ? "has schema version " + value + ", newer than this grainscale supports (2)"
               : "has meta.schema_version = '" + value + "', not a schema version this grainscale knows";
    const Run add = run_in(dir, "materials --db " + q(path) + " add --name y" + kAddArgs);
    CHECK(add.exit_code == 1);
    CHECK(add.err.find(expected) != std::string::npos);
    const Run list = run_in(dir, "materials --db " + q(path) + " list --origin user --json");
    CHECK(list.exit_code == 0);  // reads warn and use the shipped data alone
    CHECK(list.err.find(expected) != std::string::npos);
    CHECK(json::parse(list.out).at("count") == 0);
    grainscale::detail::Connection raw(path, SQLITE_OPEN_READONLY, "raw");
    grainscale::detail::Statement s(
        raw, "SELECT value, (SELECT count(*) FROM materials) FROM meta WHERE key = 'schema_version'");
    REQUIRE(s.step("read"));
    CHECK(s.column_text(0) == value);
    CHECK(s.column_int(1) == 1);
  }
}

TEST_CASE("a locked rollback-journal database: every verb fails with exit 1 and the same message", "[label:slow]") {
  TempDir dir;
  const std::string path = dir.file("locked.db");
  REQUIRE(run_in(dir, "materials --db " + q(path) + " add --name x" + kAddArgs).exit_code == 0);
  grainscale::detail::Connection other(path, SQLITE_OPEN_READWRITE, "other");
  other.exec("PRAGMA journal_mode = DELETE", "leave WAL");
  // An EXCLUSIVE lock of a rollback journal keeps readers out too (WAL readers would go on).
  other.exec("BEGIN EXCLUSIVE; INSERT INTO meta VALUES ('lock', 'held');", "lock");
  const std::string message = "user database '" + path +
                              "': database is locked (another process holds a write transaction; "
                              "waited for the busy timeout of ";
  for (const std::string& verb :
       {"materials --db " + q(path) + " --busy-timeout-ms 100 list --json",
        "materials --db " + q(path) + " --busy-timeout-ms 100 show x",
        "materials --db " + q(path) + " --busy-timeout-ms 100 add --name y" + std::string(kAddArgs),
        "collide --db " + q(path) + " --material x --radius 0.01 --speed 1",
        "match --db " + q(path) + " " + q(std::string(GRAINSCALE_EXAMPLES_DIR) + "/steel_spheres.json")}) {
    INFO(verb);
    const Run r = run_in(dir, verb);
    CHECK(r.exit_code == 1);
    CHECK(r.err.find(message) != std::string::npos);
    CHECK(r.err.find("unknown material") == std::string::npos);
    CHECK(r.out.empty());
  }
  other.exec("ROLLBACK", "unlock");
  CHECK(user_rows(dir, path) == 1);
}

#if defined(__SANITIZE_ADDRESS__)
#define GRAINSCALE_TEST_UNDER_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define GRAINSCALE_TEST_UNDER_ASAN 1
#endif
#endif

TEST_CASE("out of memory (ulimit -v) during an import: 'out of memory while running', exit 1, nothing written") {
#ifdef GRAINSCALE_TEST_UNDER_ASAN
  // AddressSanitizer reserves terabytes of address space: a virtual-memory limit stops it at start-up.
  SUCCEED("skipped under AddressSanitizer");
#else
  TempDir dir;
  // 32 MB of one CSV line with 32 million empty fields: within the 64 MiB file limit, but split
  // into fields it needs about 1 GB (a std::string each), more than the 512 MB allowed here.
  const std::string big = dir.write("huge.csv", std::string(32u << 20, ','));
  const std::string db = dir.file("user.db");
  const Run r = grainscale::test::run_cli("materials --db " + q(db) + " import " + q(big), "ulimit -v 524288 &&");
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("grainscale: failed: out of memory while running 'materials'") != std::string::npos);
  CHECK(r.err.find("internal error") == std::string::npos);
  CHECK(!std::filesystem::exists(db));
#endif
}
