// Terminal safety: control characters from scenes and databases are escaped in every text output
// (escape_control_characters, include/grainscale/terminal_text.hpp); JSON escapes them itself.
#include <catch2/catch.hpp>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_runner.hpp"
#include "grainscale/terminal_text.hpp"
#include "temp_dir.hpp"

using grainscale::escape_control_characters;
using grainscale::test::TempDir;
using namespace std::string_literals;

namespace {

// A raw control character that would reach the terminal: any C0 but \n and \t, DEL, or C1.
bool has_raw_control(const std::string& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7f) return true;
    if (c == 0xc2 && i + 1 < s.size() && static_cast<unsigned char>(s[i + 1]) <= 0x9f) return true;
  }
  return false;
}

std::string q(const std::string& s) { return grainscale::test::shell_quote(s); }

}  // namespace

TEST_CASE("escape_control_characters: C0, DEL, C1 and broken UTF-8 escaped, text, tab, newline and UTF-8 kept") {
  CHECK(escape_control_characters("Pöschel, Saluëña & Schwager: 10 µm, ±5 %") ==
        "Pöschel, Saluëña & Schwager: 10 µm, ±5 %");
  CHECK(escape_control_characters("a\tb\nc") == "a\tb\nc");
  CHECK(escape_control_characters("\x1b[31mred\x1b[0m") == "\\x1b[31mred\\x1b[0m");
  CHECK(escape_control_characters(std::string("nul\0byte", 8)) == "nul\\x00byte");
  CHECK(escape_control_characters("cr\rbell\adel\x7f") == "cr\\x0dbell\\x07del\\x7f");
  CHECK(escape_control_characters("csi \xc2\x9b"
                                  "2J, nel \xc2\x85") == "csi \\u009b2J, nel \\u0085");
  CHECK(escape_control_characters("\xc2\xa0") == "\xc2\xa0");  // U+00A0, the first character after C1
  CHECK(escape_control_characters("latin-1 \xf6 raw \x9b") == "latin-1 \\xf6 raw \\x9b");
  CHECK(escape_control_characters("cut \xc3") == "cut \\xc3");
  CHECK(escape_control_characters("") == "");
}

TEST_CASE("escape_control_characters: bidirectional embeddings, overrides and isolates escaped, other U+20xx kept") {
  // UTF-8 of U+202A..U+202E is E2 80 AA..AE, of U+2066..U+2069 E2 81 A6..A9 (RFC 3629).
  CHECK(escape_control_characters("steel \xe2\x80\xaelaets") == "steel \\u202elaets");  // RIGHT-TO-LEFT OVERRIDE
  CHECK(escape_control_characters("\xe2\x80\xaa\xe2\x80\xab\xe2\x80\xac\xe2\x80\xad") ==
        "\\u202a\\u202b\\u202c\\u202d");
  CHECK(escape_control_characters("\xe2\x81\xa6x\xe2\x81\xa9") == "\\u2066x\\u2069");
  CHECK(escape_control_characters("\xe2\x81\xa7\xe2\x81\xa8") == "\\u2067\\u2068");
  // Neighbours stay: U+2029 (E2 80 A9), U+202F (E2 80 AF, narrow no-break space), U+2065 and U+206A.
  CHECK(escape_control_characters("\xe2\x80\xa9\xe2\x80\xaf\xe2\x81\xa5\xe2\x81\xaa") ==
        "\xe2\x80\xa9\xe2\x80\xaf\xe2\x81\xa5\xe2\x81\xaa");
  CHECK(escape_control_characters("\xe2\x80\x93 en dash") == "\xe2\x80\x93 en dash");
}

TEST_CASE("a scene name and description with ESC, NUL and C1 reach no text output raw, JSON keeps them exactly") {
  TempDir dir;
  nlohmann::json scene =
      nlohmann::json::parse(grainscale::test::slurp(std::string(GRAINSCALE_EXAMPLES_DIR) + "/steel_spheres.json"));
  const std::string name =
      "evil \x1b]0;pwned\x07 \x1b[2J Pöschel \0 nul \xc2\x9b"
      "31m"s;
  scene["name"] = name;
  scene["description"] = "described \x1b[31m in red\r over";
  const std::string path = dir.write("evil.json", scene.dump());
  for (const std::string& verb : {"scale " + q(path), "plan " + q(path), "plan " + q(path) + " --format markdown",
                                  "match " + q(path) + " --top 3"}) {
    INFO(verb);
    const auto r = grainscale::test::run_cli_in(dir, verb);
    REQUIRE(r.exit_code == 0);
    CHECK_FALSE(has_raw_control(r.out));
    CHECK(r.out.find("evil \\x1b]0;pwned\\x07 \\x1b[2J Pöschel \\x00 nul \\u009b31m") != std::string::npos);
  }
  const auto md = grainscale::test::run_cli_in(dir, "plan " + q(path) + " --format markdown");
  CHECK(md.out.find("described \\x1b[31m in red\\x0d over") != std::string::npos);
  // HTML (and its inline SVG charts): XML 1.0 forbids C0 characters, so they are escaped there too.
  const auto html = grainscale::test::run_cli_in(dir, "plan " + q(path) + " --format html");
  REQUIRE(html.exit_code == 0);
  CHECK_FALSE(has_raw_control(html.out));
  CHECK(html.out.find("evil \\x1b]0;pwned\\x07") != std::string::npos);
  const auto json = grainscale::test::run_cli_in(dir, "plan " + q(path) + " --format json");
  REQUIRE(json.exit_code == 0);
  CHECK(nlohmann::json::parse(json.out).at("scene").at("name") == name);
}

TEST_CASE("notes and sources of a user material with control characters are escaped by materials list and show") {
  TempDir dir;
  const std::string db = dir.file("user.db");
  nlohmann::json rows = nlohmann::json::array();
  rows.push_back({{"name", "glassy"},
                  {"category", "glass"},
                  {"youngs_modulus_pa", 6e10},
                  {"poisson_ratio", 0.2},
                  {"density_kg_m3", 2500},
                  {"source", "a tool \x1b[8m hidden"},
                  {"notes",
                   "bell\x07 nul\0 csi\xc2\x9b"
                   "2J\nsecond line"s}});
  const std::string file = dir.write("rows.json", rows.dump());
  REQUIRE(grainscale::test::run_cli_in(dir, "materials --db " + q(db) + " import " + q(file)).exit_code == 0);
  const auto show = grainscale::test::run_cli_in(dir, "materials --db " + q(db) + " show glassy");
  REQUIRE(show.exit_code == 0);
  CHECK_FALSE(has_raw_control(show.out));
  CHECK(show.out.find("a tool \\x1b[8m hidden") != std::string::npos);
  CHECK(show.out.find("bell\\x07 nul\\x00 csi\\u009b2J\nsecond line") != std::string::npos);
  const auto json = grainscale::test::run_cli_in(dir, "materials --db " + q(db) + " show glassy --json");
  CHECK(nlohmann::json::parse(json.out).at("notes") == rows[0]["notes"]);
  const auto list = grainscale::test::run_cli_in(dir, "materials --db " + q(db) + " list --origin user");
  REQUIRE(list.exit_code == 0);
  CHECK(list.out.find("glassy") != std::string::npos);
  CHECK_FALSE(has_raw_control(list.out));
}

TEST_CASE("an error message quoting a name from a file escapes it") {
  TempDir dir;
  const auto r =
      grainscale::test::run_cli_in(dir, "collide --material \"$(printf 'st\\033[2Jeel')\" --radius 0.01 --speed 1");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("unknown material 'st\\x1b[2Jeel'") != std::string::npos);
  CHECK_FALSE(has_raw_control(r.err));
}
