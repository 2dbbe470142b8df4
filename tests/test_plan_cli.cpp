// grainscale plan and grainscale match through the real binary: the embedded default (the paper's
// example, acceptance 1), every documented JSON key (docs/report.md), Markdown tables, the HTML
// file's structure, --output, and bad flags.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>

#include "cli_runner.hpp"

using grainscale::test::run_cli;
using grainscale::test::slurp;
using nlohmann::json;

namespace {

const json* walk(const json& doc, const std::string& path) {
  // "a.b[].c": [] steps into the first element of an array (which must not be empty).
  const json* cur = &doc;
  std::size_t start = 0;
  while (start <= path.size()) {
    std::size_t dot = path.find('.', start);
    std::string part = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    bool into_array = part.size() > 2 && part.compare(part.size() - 2, 2, "[]") == 0;
    if (into_array) part.resize(part.size() - 2);
    if (!cur->is_object() || !cur->contains(part)) return nullptr;
    cur = &(*cur)[part];
    if (into_array) {
      if (!cur->is_array() || cur->empty()) return nullptr;
      cur = &(*cur)[0];
    }
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return cur;
}

// Every `key` in the first column of docs/report.md's key tables.
std::vector<std::string> documented_keys() {
  const std::string doc = slurp(std::string(GRAINSCALE_SOURCE_DIR) + "/docs/report.md");
  std::vector<std::string> keys;
  std::regex row(R"(^\| `([a-z0-9_.\[\]]+)` \|)");
  std::istringstream in(doc);
  std::string line;
  while (std::getline(in, line)) {
    std::smatch m;
    if (std::regex_search(line, m, row)) keys.push_back(m[1]);
  }
  return keys;
}

}  // namespace

TEST_CASE("plan with no arguments, run from /, prints the paper's example") {
  const auto r = run_cli("plan", "cd / &&");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("embedded default scene"));
  CHECK_THAT(r.out, Catch::Contains("alpha (lengths x' = alpha x)          0.1 "));
  CHECK_THAT(r.out, Catch::Contains("31.6"));
  CHECK_THAT(r.out, Catch::Contains("target elastic constant K' = Y/(rho(1-nu^2)) = 2.921e+06 m^2/s^2"));
  CHECK_THAT(r.out, Catch::Contains("plexiglass"));
  CHECK_THAT(r.out, Catch::Contains("elastic_constant_m2_s2 +4.04 %"));
  CHECK_THAT(r.out, Catch::Contains("damping: could not be checked"));
}

TEST_CASE("README's excerpt of grainscale plan is real output") {
  const std::string readme = slurp(std::string(GRAINSCALE_SOURCE_DIR) + "/README.md");
  const std::size_t at = readme.find("An excerpt of what the first command prints");
  REQUIRE(at != std::string::npos);
  const std::size_t start = readme.find("```text\n", at) + 8, end = readme.find("```", start);
  const auto r = run_cli("plan");
  REQUIRE(r.exit_code == 0);
  std::istringstream in(readme.substr(start, end - start));
  int lines = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line == "  ...") continue;
    INFO(line);
    CHECK_THAT(r.out, Catch::Contains(line + "\n"));
    ++lines;
  }
  CHECK(lines >= 20);
}

TEST_CASE("plan --format json: one document with every key of docs/report.md") {
  const auto r = run_cli("plan --format json");
  REQUIRE(r.exit_code == 0);
  const json doc = json::parse(r.out);  // throws (fails the test) unless it is one valid document
  const std::vector<std::string> keys = documented_keys();
  REQUIRE(keys.size() >= 40);
  for (const std::string& k : keys) {
    INFO("documented key " << k);
    CHECK(walk(doc, k) != nullptr);
  }
  CHECK(doc["schema_version"] == 1);
  CHECK(doc["alpha"].get<double>() == Approx(0.1).epsilon(1e-15));
  CHECK(doc["time_factor"].get<double>() == Approx(std::sqrt(0.1)).epsilon(1e-15));
  CHECK(doc["observation_times"][0]["scaled_s"].get<double>() == Approx(31.6227766).epsilon(1e-8));
  CHECK(doc["target_elastic_constant_m2_s2"].get<double>() ==
        Approx(2.06e11 / (7700 * (1 - 0.29 * 0.29)) * 0.1).epsilon(1e-12));
  // Plexiglass among the top three: K = 3.2e9 / (1200 (1 - 0.35^2)) = 3.0389e6, +4.04 %.
  bool found = false;
  for (int i = 0; i < 3; ++i) {
    const json& c = doc["candidates"][i];
    if (c["name"] != "plexiglass") continue;
    found = true;
    const json& k = c["mismatch"]["elastic_constant_m2_s2"];
    const double expected =
        std::log(3.2e9 / (1200 * (1 - 0.35 * 0.35)) / doc["target_elastic_constant_m2_s2"].get<double>());
    CHECK(k["log_ratio"].get<double>() == Approx(expected).epsilon(1e-12));
    CHECK(k["percent"].get<double>() == Approx(4.04).margin(0.005));
    CHECK(c["damping_checked"] == false);
    CHECK(c["mismatch"]["damping_s"]["log_ratio"].is_null());
  }
  CHECK(found);
  CHECK(doc["damping_checked"] == false);
}

TEST_CASE("plan --format markdown: pipe tables with header separators") {
  const auto r = run_cli("plan --format markdown");
  REQUIRE(r.exit_code == 0);
  std::istringstream in(r.out);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  auto columns = [](const std::string& l) {
    int n = 0;
    for (std::size_t i = 0; i < l.size(); ++i) n += l[i] == '|' && (i == 0 || l[i - 1] != '\\');
    return n;
  };
  int tables = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].empty() || lines[i][0] != '|' || (i > 0 && !lines[i - 1].empty() && lines[i - 1][0] == '|')) continue;
    ++tables;  // a table starts: header, separator, rows with the same column count
    REQUIRE(i + 1 < lines.size());
    CHECK(std::regex_match(lines[i + 1], std::regex(R"(^(\|-{3,})+\|$)")));
    const int n = columns(lines[i]);
    for (std::size_t j = i + 1; j < lines.size() && !lines[j].empty() && lines[j][0] == '|'; ++j) {
      INFO(lines[j]);
      CHECK(columns(lines[j]) == n);
    }
  }
  CHECK(tables >= 6);
}

TEST_CASE("plan --format html: self-contained, both charts") {
  const std::string path = std::string(P_tmpdir) + "/gs_plan_test_" + std::to_string(::getpid()) + ".html";
  std::remove(path.c_str());
  auto r = run_cli("plan --format html --output '" + path + "'");
  REQUIRE(r.exit_code == 0);
  const std::string html = slurp(path);
  CHECK(html.rfind("<!DOCTYPE html>", 0) == 0);
  CHECK_THAT(html, Catch::Contains("<figure id=\"ashby-chart\">"));
  CHECK_THAT(html, Catch::Contains("<figure id=\"restitution-chart\">"));
  CHECK_THAT(html, Catch::Contains("id=\"target-line\""));
  CHECK_THAT(html, Catch::Contains("<polyline id=\"original\""));
  CHECK_THAT(html, Catch::Contains("<polyline id=\"candidate-1\""));
  auto count = [&](const std::string& s) {
    std::size_t n = 0;
    for (std::size_t at = html.find(s); at != std::string::npos; at = html.find(s, at + 1)) ++n;
    return n;
  };
  CHECK(count("<svg") == 2);
  CHECK(count("</svg>") == 2);
  CHECK(count("<table>") == count("</table>"));
  // No external assets: the only URL is the SVG namespace.
  CHECK(count("http") == count("http://www.w3.org/2000/svg"));
  CHECK(count("src=") == 0);
  CHECK(count("href") == 0);

  // --output refuses to overwrite without --force.
  r = run_cli("plan --format html --output '" + path + "'");
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("--output") && Catch::Contains("--force"));
  r = run_cli("plan --format json --output '" + path + "' --force");
  CHECK(r.exit_code == 0);
  CHECK(json::parse(slurp(path))["schema_version"] == 1);
  std::remove(path.c_str());
}

TEST_CASE("match: the centrifuge example finds n = 20 for the original material") {
  const auto r = run_cli("match '" + std::string(GRAINSCALE_EXAMPLES_DIR) + "/steel_centrifuge.json' --json --top 100");
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const json doc = json::parse(r.out);
  bool found = false;
  for (const json& c : doc["candidates"]) {
    if (!c["is_original"].get<bool>()) continue;
    found = true;
    CHECK(c["centrifuge_factor"].get<double>() == Approx(20.0).epsilon(1e-9));
    CHECK(c["mismatch"]["damping_s"]["log_ratio"].get<double>() == Approx(std::log(20.0)).epsilon(1e-9));
    CHECK(c["damping_checked"] == true);
  }
  CHECK(found);
  const auto table = run_cli("match '" + std::string(GRAINSCALE_EXAMPLES_DIR) + "/steel_spheres.json' --top 3");
  REQUIRE(table.exit_code == 0);
  CHECK_THAT(table.out, Catch::Contains("unchecked"));
}

TEST_CASE("plan and match reject nonsense flags with exit 2, naming flag, value and range") {
  struct Case {
    std::string args, fragment;
  };
  const std::string scene = "'" + std::string(GRAINSCALE_EXAMPLES_DIR) + "/steel_spheres.json'";
  for (const Case& c : std::vector<Case>{
           {"plan --format pdf", "--format = \"pdf\" is not a report format; allowed: text, json, markdown, html"},
           {"plan --top 0", "--top = 0 is out of range: must lie in [1, 1000]"},
           {"plan --top 1001", "--top = 1001 is out of range"},
           {"plan --frames-per-collision 0", "--frames-per-collision = 0 is out of range"},
           {"plan --category metals", "--category = \"metals\" is not a material category; allowed: metal"},
           {"plan --restitution exact", "--restitution"},
           {"plan --output ''", "--output"},
           {"plan /nonexistent/scene.json", "cannot read the scene file"},
           {"match " + scene + " --top -3", "--top = -3 is out of range"},
           {"match " + scene + " --category wood2", "--category = \"wood2\""},
           {"match", "scene is required"},
       }) {
    INFO(c.args);
    const auto r = run_cli(c.args);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains(c.fragment));
  }
  for (const char* verb : {"plan --help", "match --help"}) {
    const auto r = run_cli(verb);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Contains("Examples:"));
  }
}
