// `grainscale simulate`: flags, errors, export, and acceptance 2 of issue 8 — a small inclined
// plane, original against correctly scaled alpha = 16 (profiles agree within their statistical
// error) and naive alpha = 16 (differs by more than its error).
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <sstream>
#include <utility>
#include <vector>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "grainscale/lammps.hpp"
#include "lammps_collision_support.hpp"

namespace {

struct Run {
  int exit_code = -1;
  std::string out, err;
};

Run cli(const std::string& args, const std::string& dir) {
  const std::string out = dir + "/stdout", err = dir + "/stderr";
  const std::string cmd = std::string("'") + GRAINSCALE_CLI + "' " + args + " > '" + out + "' 2> '" + err + "'";
  const int status = std::system(cmd.c_str());
  Run r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream o(out), e(err);
  r.out.assign(std::istreambuf_iterator<char>(o), {});
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  return r;
}

const std::string kScene = std::string(GRAINSCALE_TEST_DATA_DIR) + "/inclined_plane_small.json";

}  // namespace

TEST_CASE("simulate: bad flags exit 2 naming the flag, value and range", "[simulate][cli]") {
  const std::string dir = grainscale::test::fresh_directory("simulate_flags");
  Run r = cli("simulate '" + kScene + "' --ranks 0 --workdir '" + dir + "/w'", dir);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("--ranks = 0") && Catch::Contains("[1, 4096]"));
  r = cli("simulate '" + kScene + "' --alpha -3 --workdir '" + dir + "/w'", dir);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("--alpha = -3"));
  r = cli("simulate '" + kScene + "' --case bogus:4 --workdir '" + dir + "/w'", dir);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("--case") && Catch::Contains("correct:ALPHA"));
  r = cli("simulate '" + kScene + "' --scaling sideways", dir);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("--scaling"));
  r = cli("simulate '" + kScene + "' --duration -1 --workdir '" + dir + "/w'", dir);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("--duration = -1"));
}

TEST_CASE("simulate: a missing lmp is a clear error (exit 1) saying how to install it", "[simulate][cli]") {
  const std::string dir = grainscale::test::fresh_directory("simulate_nolmp");
  const Run r = cli("simulate '" + kScene + "' --lmp /nonexistent/lmp --workdir '" + dir + "/w'", dir);
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.err, Catch::Contains("not found") && Catch::Contains("apt-get install lammps"));
}

TEST_CASE("simulate --export writes the decks and stops", "[simulate][cli]") {
  const std::string dir = grainscale::test::fresh_directory("simulate_export");
  const Run r = cli("simulate '" + kScene + "' --alpha 16 --scaling both --export '" + dir + "/decks' --json", dir);
  REQUIRE(r.exit_code == 0);
  const auto doc = nlohmann::json::parse(r.out);
  CHECK(doc["decks"].size() == 3);
  for (const char* sub : {"original", "correct_alpha_16", "naive_alpha_16"}) {
    std::ifstream in(dir + "/decks/" + sub + "/" + grainscale::kDeckInput);
    CHECK(in.good());
  }
  CHECK(std::ifstream(dir + "/decks/run_all.sh").good());
  // The binning is stated for every deck: 16 classes, snapped, so no restitution shift (issue 8).
  for (const auto& deck : doc["decks"]) {
    CHECK(deck["size_classes"] == 16);
    CHECK(deck["radius_binning"] == "snap");
    CHECK(deck["binning_restitution_shift"].get<double>() < 1e-12);
    // Half a class width of R (1 +- 0.1) in 16 classes, relative to the smallest radius.
    CHECK(deck["max_radius_snap"].get<double>() <= 0.1 / 16 / 0.9 + 1e-12);
  }
}

TEST_CASE("simulate reads the scene schema: errors name the file and the JSON pointer", "[simulate][cli]") {
  const std::string dir = grainscale::test::fresh_directory("simulate_schema");
  Run r = cli("simulate '" + std::string(GRAINSCALE_EXAMPLES_DIR) + "/steel_spheres.json' --export '" + dir + "/d'",
              dir);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("steel_spheres.json: /simulation: missing"));
  {
    std::ifstream in(kScene);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    text.replace(text.find("\"particle_count\""), 16, "\"particles_count\"");
    std::ofstream(dir + "/typo.json") << text;
  }
  r = cli("simulate '" + dir + "/typo.json' --export '" + dir + "/d'", dir);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("typo.json: /simulation/particles_count: unknown key"));
}

// ~2 minutes on one loaded core: 100 particles, 3 runs of 45 s (a 40 s averaging window; with
// 20 s the correct case's chi2/bin scattered over 0.6-3.2 between seeds, docs/simulate.md). The
// thresholds are the comparison's own (chi2 per bin <= 2 against the block-average errors).
TEST_CASE("simulate: correct alpha = 16 collapses onto the original, naive alpha = 16 does not",
          "[simulate][lammps][cli][label:lammps][label:slow][label:statistical]") {
  REQUIRE(!grainscale::find_executable("lmp").empty());
  const std::string dir = grainscale::test::fresh_directory("simulate_small");
  const Run r = cli("simulate '" + kScene + "' --alpha 16 --scaling both --json --workdir '" + dir + "/w'", dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const auto doc = nlohmann::json::parse(r.out);
  REQUIRE(doc["runs"].size() == 3);
  const auto& correct = doc["runs"][1];
  const auto& naive = doc["runs"][2];
  REQUIRE(correct["case"] == "correct alpha=16");
  REQUIRE(naive["case"] == "naive alpha=16");
  const auto& c = correct["vs_original"];
  const auto& n = naive["vs_original"];
  WARN("correct alpha=16: rms diff " << c["rms_difference"] << " rms err " << c["rms_error"] << " chi2/bin "
                                     << c["chi2_per_bin"] << "; naive alpha=16: rms diff " << n["rms_difference"]
                                     << " rms err " << n["rms_error"] << " chi2/bin " << n["chi2_per_bin"]);
  CHECK(c["agree_within_error"] == true);
  CHECK(n["agree_within_error"] == false);
  CHECK(n["rms_difference"].get<double>() > 2.0 * n["rms_error"].get<double>());
  std::ifstream svg(doc["svg"].get<std::string>());
  CHECK(svg.good());
}

// --compare-with: the same deck on the same rank count is deterministic, so a run compared with
// its own earlier output must match bin for bin (difference exactly 0); and a reference that
// cannot be compared is rejected before anything runs. ~10 s: 100 particles, 4 s, naive 49.
TEST_CASE("simulate --compare-with compares each case with an earlier run's output",
          "[simulate][lammps][cli][label:lammps][label:slow]") {
  REQUIRE(!grainscale::find_executable("lmp").empty());
  const std::string dir = grainscale::test::fresh_directory("simulate_compare");
  const std::string common = "simulate '" + kScene + "' --case naive:49 --duration 4 --json --workdir '" + dir + "/w'";
  const Run first = cli(common, dir);
  INFO(first.err);
  REQUIRE(first.exit_code == 0);
  std::ofstream(dir + "/first.json") << first.out;

  const Run second = cli(common + " --compare-with '" + dir + "/first.json'", dir);
  INFO(second.err);
  REQUIRE(second.exit_code == 0);
  const auto doc = nlohmann::json::parse(second.out);
  CHECK(doc["reference"]["file"] == dir + "/first.json");
  CHECK(doc["reference"]["ranks"] == 1);
  REQUIRE(doc["runs"].size() == 2);
  for (const auto& run : doc["runs"]) {
    INFO(run["case"]);
    REQUIRE(run.contains("vs_reference"));
    CHECK(run["vs_reference"]["bins"].get<int>() > 0);
    CHECK(run["vs_reference"]["max_abs_difference"] == 0.0);
    CHECK(run["vs_reference"]["chi2_per_bin"] == 0.0);
    CHECK(run["vs_reference"]["agree_within_error"] == true);
  }

  // Rejected before any run (exit 2, naming the file and what is wrong).
  std::ofstream(dir + "/not_json.json") << "{\"runs\": [";
  Run r = cli(common + " --compare-with '" + dir + "/not_json.json'", dir);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("not_json.json") && Catch::Contains("not valid JSON"));
  std::ofstream(dir + "/no_runs.json") << "{\"scene\": \"x\"}";
  r = cli(common + " --compare-with '" + dir + "/no_runs.json'", dir);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("/runs is missing"));
  auto other = nlohmann::json::parse(first.out);
  other["runs"][0]["profile"]["error"][1] = "x";
  std::ofstream(dir + "/bad_value.json") << other.dump();
  r = cli(common + " --compare-with '" + dir + "/bad_value.json'", dir);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("/runs/0/profile/error/1 is not a finite number"));
  other = nlohmann::json::parse(first.out);
  for (auto& run : other["runs"]) run["case"] = "correct alpha=4";
  std::ofstream(dir + "/no_match.json") << other.dump();
  r = cli(common + " --compare-with '" + dir + "/no_match.json'", dir);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("none of its cases (correct alpha=4, correct alpha=4) is run here"));
  r = cli(common + " --compare-with '" + dir + "/first.json' --export '" + dir + "/e'", dir);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("cannot be combined with --export"));
}

// --seeds: each case runs once per seed (the scene's seed 1, then 2), in its own directory; the
// profile is the mean of the seeds' profiles (recomputed here from the per-seed output) and its
// error is at least the scatter's standard error. ~10 s: 100 particles, 3 s, naive 49.
TEST_CASE("simulate --seeds runs independent realisations and averages them",
          "[simulate][lammps][cli][label:lammps][label:slow]") {
  REQUIRE(!grainscale::find_executable("lmp").empty());
  const std::string dir = grainscale::test::fresh_directory("simulate_seeds");
  const Run r = cli("simulate '" + kScene + "' --case naive:49 --duration 3 --seeds 2 --json --workdir '" + dir +
                        "/w'",
                    dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(r.err, Catch::Contains("seed 2 (2/2)"));
  const auto doc = nlohmann::json::parse(r.out);
  CHECK(doc["seeds"] == 2);
  for (const auto& run : doc["runs"]) {
    INFO(run["case"]);
    REQUIRE(run["realisations"].size() == 2);
    CHECK(run["realisations"][0]["seed"] == 1);
    CHECK(run["realisations"][1]["seed"] == 2);
    CHECK(std::ifstream(run["realisations"][1]["dir"].get<std::string>() + "/" + grainscale::kDeckProfile).good());
    const auto& p0 = run["realisations"][0]["profile"]["packing_fraction"];
    const auto& p1 = run["realisations"][1]["profile"]["packing_fraction"];
    const auto& mean = run["profile"]["packing_fraction"];
    const auto& err = run["profile"]["error"];
    REQUIRE(mean.size() == p0.size());
    bool differ = false;
    for (std::size_t k = 0; k < mean.size(); ++k) {
      const double a = p0[k].get<double>(), b = p1[k].get<double>();
      differ = differ || a != b;
      CHECK(mean[k].get<double>() == Approx((a + b) / 2).margin(1e-15));
      // Two runs: s / sqrt(2) = |a - b| / 2.
      CHECK(err[k].get<double>() >= std::fabs(a - b) / 2 * (1 - 1e-12));
    }
    CHECK(differ);  // different seeds, different realisations
  }
}

namespace {

// The children of `parent` (from /proc/PID/stat: pid, state, ppid, pgrp).
std::vector<std::pair<pid_t, pid_t>> children_with_groups(pid_t parent) {
  std::vector<std::pair<pid_t, pid_t>> out;
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(e.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    const auto close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    long ppid = 0, pgrp = 0;
    if (rest >> state >> ppid >> pgrp && ppid == parent) out.push_back({std::stoi(name), static_cast<pid_t>(pgrp)});
  }
  return out;
}

}  // namespace

TEST_CASE("simulate --ranks 2 killed by SIGTERM or SIGINT leaves no process of its LAMMPS group and no profile",
          "[simulate][lammps][cli][label:lammps]") {
  for (const int signal : {SIGTERM, SIGINT}) {
    INFO("signal " << signal);
    char pattern[] = "/tmp/grainscale-simulate-kill-XXXXXX";
    REQUIRE(::mkdtemp(pattern));
    const std::string dir = pattern;
    const pid_t pid = ::fork();
    if (pid == 0) {
      ::setpgid(0, 0);  // like a shell job: the test's signal reaches grainscale only
      ::signal(signal, SIG_DFL);
      const std::string work = dir + "/w";
      ::execl(GRAINSCALE_CLI, GRAINSCALE_CLI, "simulate", kScene.c_str(), "--case", "naive:49", "--duration", "30",
              "--ranks", "2", "--workdir", work.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // Wait for the LAMMPS group (mpirun, led by grainscale's child) and for its ranks to start.
    pid_t group = 0;
    for (int i = 0; i < 600 && group == 0; ++i) {
      for (const auto& [child, pgrp] : children_with_groups(pid)) {
        if (child == pgrp && !children_with_groups(child).empty()) group = pgrp;
      }
      if (group == 0) ::usleep(100000);
    }
    REQUIRE(group != 0);
    CHECK(group != ::getpgrp());  // its own process group, not grainscale's
    ::sleep(1);
    ::kill(pid, signal);
    int status = 0;
    ::waitpid(pid, &status, 0);
    CHECK(WIFSIGNALED(status));
    if (WIFSIGNALED(status)) CHECK(WTERMSIG(status) == signal);
    // Nothing of the group is left: grainscale waited for it before it ended.
    errno = 0;
    CHECK(::kill(-group, 0) == -1);
    CHECK(errno == ESRCH);
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
      CHECK(e.path().filename() != grainscale::kDeckProfile);
    }
    std::filesystem::remove_all(dir);
  }
}
