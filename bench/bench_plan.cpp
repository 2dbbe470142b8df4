// Times `grainscale plan` on the embedded default scene: (a) the whole CLI process, started N
// times (wall time: what a user waits for; CPU time and peak memory of the children from
// getrusage), and (b) the library call make_plan + render_plan in process, with the default 1000
// uncertainty samples and without them. Also the whole process of
// `grainscale match examples/sediment_centrifuge.json` (free alpha and n, lab-fluid search) and,
// given a user database, of `grainscale plan --db DB` (bench/make_large_user_db.py generates the
// 76,000-row one), with its peak resident memory. `grainscale --version` (process start) runs
// interleaved with them. Each child is measured alone (fork/exec, wait4: no shell, unlike the
// figures before 2026-12-18, which included the shell). Prints median, minimum and maximum.
// Targets (issue 13, acceptance 3): plan <= 12 ms CPU, match <= 40 ms, plan with the 76,000-row
// user database <= 1.5 s and <= 200 MB peak; not asserted (timings move with the load).
// Usage: [GRAINSCALE_BENCH_BEFORE=OLD_BINARY] bench_plan [N = 20] [USER_DB]
// (the user database runs min(N, 5) times). Results: docs/PERFORMANCE.md, "Plan".
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "grainscale/plan.hpp"
#include "grainscale/report.hpp"
#include "grainscale/resolver.hpp"

namespace {

using Clock = std::chrono::steady_clock;

void summary(const char* what, std::vector<double> t) {
  std::sort(t.begin(), t.end());
  std::printf("%-52s median %8.2f ms   min %8.2f ms   max %8.2f ms   (n = %zu)\n", what, 1e3 * t[t.size() / 2],
              1e3 * t.front(), 1e3 * t.back(), t.size());
}

struct Process {
  double wall_s = 0.0, cpu_s = 0.0;  // cpu: user + system of the child
  long peak_rss_kb = 0;
};

// Runs argv (no shell) once and measures that child alone (wait4).
Process run(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const auto t0 = Clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!std::freopen("/dev/null", "w", stdout)) std::_Exit(127);
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  int status = 0;
  rusage u{};
  if (pid < 0 || ::wait4(pid, &status, 0, &u) != pid || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "bench_plan: %s ... failed\n", args[0].c_str());
    std::exit(1);
  }
  Process p;
  p.wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  p.cpu_s = static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
            1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  p.peak_rss_kb = u.ru_maxrss;
  return p;
}

void report(const char* what, const std::vector<Process>& runs) {
  std::vector<double> wall, cpu;
  long rss = 0;
  for (const Process& p : runs) {
    wall.push_back(p.wall_s);
    cpu.push_back(p.cpu_s);
    rss = std::max(rss, p.peak_rss_kb);
  }
  summary((std::string(what) + " (process, wall)").c_str(), wall);
  summary((std::string(what) + " (process, CPU)").c_str(), cpu);
  std::printf("%-52s %8.1f MB (largest of the runs)\n", (std::string(what) + " (peak RSS)").c_str(), rss / 1024.0);
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20;
  const std::string cli = GRAINSCALE_CLI;
  // GRAINSCALE_BENCH_BEFORE=BINARY: another build (e.g. of an older commit), run interleaved with
  // this one, for before/after figures measured under the same load.
  const char* before_env = std::getenv("GRAINSCALE_BENCH_BEFORE");
  std::vector<std::string> binaries{cli};
  if (before_env && *before_env) binaries.emplace_back(before_env);
  for (std::size_t b = 0; b < binaries.size(); ++b)
    std::printf("%s: %s\n", b == 0 ? "this build" : "before", binaries[b].c_str());
  std::fflush(stdout);  // not inherited by the children's buffers
  // Interleaved: plan, --version (process start), match, so the load hits all of them alike.
  std::vector<std::vector<Process>> plan(binaries.size()), version(binaries.size()), match(binaries.size()),
      large(binaries.size());
  for (int i = 0; i < n; ++i) {
    for (std::size_t b = 0; b < binaries.size(); ++b) {
      plan[b].push_back(run({binaries[b], "plan", "--format", "json"}));
      version[b].push_back(run({binaries[b], "--version"}));
      match[b].push_back(run({binaries[b], "match", GRAINSCALE_EXAMPLES_DIR "/sediment_centrifuge.json"}));
    }
  }
  for (int i = 0; argc > 2 && i < std::min(n, 5); ++i) {
    for (std::size_t b = 0; b < binaries.size(); ++b)
      large[b].push_back(run({binaries[b], "plan", "--db", argv[2], "--format", "json"}));
  }
  for (std::size_t b = 0; b < binaries.size(); ++b) {
    const std::string who = b == 0 ? "" : "[before] ";
    report((who + "grainscale plan --format json").c_str(), plan[b]);
    report((who + "grainscale --version").c_str(), version[b]);
    report((who + "grainscale match sediment_centrifuge.json").c_str(), match[b]);
    if (argc > 2) report((who + "grainscale plan --db USER_DB").c_str(), large[b]);
  }

  std::vector<double> lib, text;
  auto db = std::make_shared<const grainscale::MaterialDatabase>();
  const grainscale::Scene scene =
      grainscale::parse_scene(grainscale::default_plan_scene_json(), grainscale::database_material_resolver(db));
  std::size_t bytes = 0;
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    const grainscale::Plan p = grainscale::make_plan(scene, *db, {}, true);
    const auto t1 = Clock::now();
    bytes += grainscale::render_plan(p, grainscale::ReportFormat::html).size();
    lib.push_back(std::chrono::duration<double>(t1 - t0).count());
    text.push_back(std::chrono::duration<double>(Clock::now() - t1).count());
  }
  std::vector<double> no_mc;
  grainscale::PlanOptions without;
  without.match.uncertainty_samples = 0;
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    const grainscale::Plan p = grainscale::make_plan(scene, *db, without, true);
    no_mc.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  summary("make_plan (66 candidates, 16 speeds each)", lib);
  summary("make_plan without uncertainty (--samples 0)", no_mc);
  summary("render_plan html", text);
  std::printf("(html %zu bytes per report)\n", bytes / static_cast<std::size_t>(n));
  return 0;
}
