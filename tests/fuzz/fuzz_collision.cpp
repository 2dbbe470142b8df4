// Fuzz target: the collision solver's parameter path. Random doubles (including NaN, inf,
// denormals, huge and tiny values) -> Body::sphere / Body::wall -> make_contact ->
// collision_scales -> collide() with CollisionSolver::solve and a reduced step limit.
// Contract (fuzz_contract.hpp): an InputError, or finite scales and a result that either ended
// (restitution in [0, 1], finite SI duration, overlap and force) or reports why it did not
// (termination reason and message), within the step limit.
#include <fuzzer/FuzzedDataProvider.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>

#include "fuzz_contract.hpp"
#include "grainscale/collision.hpp"
#include "grainscale/contact.hpp"

namespace {

using grainscale::fuzz::require;

constexpr long kMaxSteps = 4000;

// A double that is often one of the values that break numerics, and otherwise either raw bits
// or `typical` times a power of ten in [1e-40, 1e40].
double pick(FuzzedDataProvider& in, double typical) {
  static constexpr double kSpecial[] = {std::numeric_limits<double>::quiet_NaN(),
                                        std::numeric_limits<double>::infinity(),
                                        -std::numeric_limits<double>::infinity(),
                                        0.0,
                                        -0.0,
                                        std::numeric_limits<double>::denorm_min(),
                                        DBL_MIN,
                                        DBL_MAX,
                                        -DBL_MAX,
                                        1e-300,
                                        1e300,
                                        -1.0,
                                        1.0,
                                        0.5,
                                        0.4999999999999999,
                                        -0.9999999999999999};
  switch (in.ConsumeIntegralInRange<int>(0, 3)) {
    case 0: return kSpecial[in.ConsumeIntegralInRange<std::size_t>(0, std::size(kSpecial) - 1)];
    case 1: return in.ConsumeFloatingPoint<double>();
    case 2: {
      double bits = 0.0;
      const auto bytes = in.ConsumeBytes<std::uint8_t>(sizeof bits);
      if (!bytes.empty()) std::memcpy(&bits, bytes.data(), bytes.size());
      return bits;
    }
    default: return typical * std::pow(10.0, in.ConsumeIntegralInRange<int>(-40, 40));
  }
}

grainscale::ElasticMaterial material(FuzzedDataProvider& in) {
  grainscale::ElasticMaterial m;
  m.youngs_modulus_pa = pick(in, 2e11);
  m.poisson_ratio = in.ConsumeBool() ? pick(in, 0.3) : in.ConsumeFloatingPointInRange<double>(-1.0, 0.5);
  m.density_kg_m3 = pick(in, 7700.0);
  if (in.ConsumeIntegralInRange<int>(0, 7) != 0) m.damping_s = pick(in, 2e-5);
  return m;
}

std::string describe(const grainscale::ElasticMaterial& m) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "Y=%.17g nu=%.17g rho=%.17g A=%.17g", m.youngs_modulus_pa, m.poisson_ratio,
                m.density_kg_m3, m.damping_s ? *m.damping_s : -1.0);
  return buf;
}

// The inputs, prefixed to every broken-contract message (a crash report then says what failed).
std::string g_inputs;

void require_valid(bool condition, const std::string& what) { require(condition, what + " for " + g_inputs); }

void check_result(const grainscale::PhysicalCollision& c) {
  const grainscale::CollisionScales& s = c.scales;
  require_valid(std::isfinite(s.beta) && s.beta >= 0.0, "beta not finite and >= 0");
  require_valid(std::isfinite(s.xi0_m) && s.xi0_m > 0.0, "xi0 not finite and > 0");
  require_valid(std::isfinite(s.tau0_s) && s.tau0_s > 0.0, "tau0 not finite and > 0");
  require_valid(std::isfinite(s.force0_n) && s.force0_n > 0.0, "force0 not finite and > 0");
  const grainscale::CollisionResult& r = c.result;
  require_valid(r.solver.steps <= kMaxSteps,
                "took " + std::to_string(r.solver.steps) + " steps, limit " + std::to_string(kMaxSteps));
  if (r.ended) {
    require_valid(r.termination == grainscale::Termination::ended, "ended but termination is not 'ended'");
    require_valid(std::isfinite(r.restitution) && r.restitution >= 0.0 && r.restitution <= 1.0,
                  "restitution outside [0, 1]: " + std::to_string(r.restitution));
    require_valid(std::isfinite(c.duration_s) && c.duration_s > 0.0, "duration not finite and > 0");
    require_valid(std::isfinite(c.max_overlap_m) && c.max_overlap_m > 0.0, "max overlap not finite and > 0");
    require_valid(std::isfinite(c.peak_force_n) && c.peak_force_n > 0.0, "peak force not finite and > 0");
  } else {
    require_valid(r.termination != grainscale::Termination::ended, "not ended but termination is 'ended'");
    require_valid(!r.message.empty(), "a collision that did not end has no message");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace grainscale;
  static CollisionSolver solver = [] {
    CollisionOptions o;
    o.max_steps = kMaxSteps;
    return CollisionSolver(o);
  }();
  FuzzedDataProvider in(data, size);
  const ElasticMaterial m1 = material(in);
  const ElasticMaterial m2 = in.ConsumeBool() ? m1 : material(in);
  const double r1 = pick(in, 0.1);
  const bool wall = in.ConsumeIntegralInRange<int>(0, 3) == 0;
  const double r2 = in.ConsumeBool() ? r1 : pick(in, 0.1);
  const double speed = pick(in, 1.0);
  const EndCriterion criterion = in.ConsumeBool() ? EndCriterion::overlap : EndCriterion::force;

  char buf[120];
  std::snprintf(buf, sizeof buf, " radius1=%.17g radius2=%.17g wall=%d speed=%.17g criterion=%s", r1, r2, wall, speed,
                to_string(criterion));
  g_inputs = "body 1 " + describe(m1) + ", body 2 " + describe(m2) + buf;
  fuzz::accepts_or_rejects([&] {
    const Body a = Body::sphere(m1, r1);
    const Body b = wall ? Body::wall(m2) : Body::sphere(m2, r2);
    const ContactPair pair = make_contact(a, b);
    check_result(collide(pair, speed, criterion, solver));
  });
  return 0;
}
