// Times `grainscale plan` on the embedded default scene: (a) the whole CLI process, started N
// times (wall time: what a user waits for), and (b) the library call make_plan + render_plan in
// process, with the default 1000 uncertainty samples and without them. Prints median, minimum and
// maximum. Acceptance: the whole process (default plan, uncertainty included) at most 100 ms.
// Usage: bench_plan [N = 20]     Results: docs/PERFORMANCE.md, "Plan".
#include <sys/resource.h>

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
  std::printf("%-44s median %8.2f ms   min %8.2f ms   max %8.2f ms   (n = %zu)\n", what, 1e3 * t[t.size() / 2],
              1e3 * t.front(), 1e3 * t.back(), t.size());
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::max(1, std::atoi(argv[1])) : 20;
  std::vector<double> cli, lib, text;
  auto children_cpu_s = [] {
    rusage u{};
    ::getrusage(RUSAGE_CHILDREN, &u);
    return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  };
  const double cpu0 = children_cpu_s();
  const std::string cmd = std::string("'") + GRAINSCALE_CLI + "' plan --format json >/dev/null";
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    if (std::system(cmd.c_str()) != 0) {
      std::fprintf(stderr, "bench_plan: %s failed\n", cmd.c_str());
      return 1;
    }
    cli.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  const double cli_cpu_per_run = (children_cpu_s() - cpu0) / n;
  auto db = std::make_shared<const grainscale::MaterialDatabase>();
  const grainscale::Scene scene =
      grainscale::parse_scene(grainscale::default_plan_scene_json(), grainscale::database_material_resolver(db));
  std::size_t bytes = 0;
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    const grainscale::Plan plan = grainscale::make_plan(scene, *db, {}, true);
    const auto t1 = Clock::now();
    bytes += grainscale::render_plan(plan, grainscale::ReportFormat::html).size();
    lib.push_back(std::chrono::duration<double>(t1 - t0).count());
    text.push_back(std::chrono::duration<double>(Clock::now() - t1).count());
  }
  summary("grainscale plan --format json (process, wall)", cli);
  std::printf("%-44s mean   %8.2f ms (user + system, incl. the shell)\n", "grainscale plan --format json (process, CPU)",
              1e3 * cli_cpu_per_run);
  std::vector<double> no_mc;
  grainscale::PlanOptions without;
  without.match.uncertainty_samples = 0;
  for (int i = 0; i < n; ++i) {
    const auto t0 = Clock::now();
    const grainscale::Plan plan = grainscale::make_plan(scene, *db, without, true);
    no_mc.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  }
  summary("make_plan (66 candidates, 16 speeds each)", lib);
  summary("make_plan without uncertainty (--samples 0)", no_mc);
  summary("render_plan html", text);
  std::printf("(html %zu bytes per report)\n", bytes / static_cast<std::size_t>(n));
  return 0;
}
