// Test support: one head-on collision run through the exported deck in `lmp`.
#pragma once

#include <cmath>
#include <cstdlib>
#include <string>

#include <unistd.h>

#include "grainscale/lammps.hpp"

namespace grainscale::test {

inline std::string fresh_directory(const std::string& name) {
  const char* base = std::getenv("TMPDIR");
  std::string dir = std::string(base ? base : "/tmp") + "/grainscale_test_" + name + "_" + std::to_string(::getpid());
  std::string cmd = "rm -rf '" + dir + "' && mkdir -p '" + dir + "'";
  if (std::system(cmd.c_str()) != 0) return "";
  return dir;
}

struct LammpsCollision {
  double restitution = 0.0;
  double timestep_s = 0.0;
  double collision_s = 0.0;
  long steps = 0;
};

/// Head-on collision of two equal spheres (or a sphere on the flat wall) at impact speed g.
/// `youngs_override_wall`: pass the wall this E without the exporter's compensation (negative: off).
inline LammpsCollision lammps_collision(const GranularMaterial& material, double radius_m, double speed_m_s,
                                        EndCriterion criterion, bool wall, double steps_per_collision,
                                        const std::string& name, std::string deck_edit_from = "",
                                        std::string deck_edit_to = "") {
  GranularSystem s;
  s.label = name;
  s.effects = {Effect::hertz, Effect::viscoelastic};
  s.material = material;
  s.periodic_x = false;
  s.length_m = 4 * radius_m;
  s.height_m = 4 * radius_m;
  RunOptions o;
  o.criterion = criterion;
  o.reference_impact_speed_m_s = speed_m_s;
  o.steps_per_collision = steps_per_collision;
  o.size_classes = 1;
  o.profile_bin_m = radius_m;
  o.profile_top_m = 10 * radius_m;
  // First the deck of the bare pair, to learn the timestep; then place the bodies a few steps apart.
  s.base = wall ? BaseKind::flat_wall : BaseKind::none;
  s.spheres = {PlacedSphere{0, 3 * radius_m, radius_m, 0, 0}};
  if (!wall) s.spheres.push_back(PlacedSphere{3 * radius_m, 3 * radius_m, radius_m, 0, 0});
  o.duration_s = 1.0;
  o.steady_from_s = 0.0;
  o.block_s = o.sample_s = 1.0;
  const LammpsDeck probe = make_deck(s, o);
  const double dt = probe.timestep_s, tc = probe.shortest_collision_s;
  const double gap = 3.5 * speed_m_s * dt;  // reached after ~3.5 steps
  if (wall) {
    s.spheres = {PlacedSphere{2 * radius_m, radius_m + gap, radius_m, 0, -speed_m_s}};
  } else {
    s.spheres = {PlacedSphere{0, 3 * radius_m, radius_m, 0.5 * speed_m_s, 0},
                 PlacedSphere{2 * radius_m + gap, 3 * radius_m, radius_m, -0.5 * speed_m_s, 0}};
  }
  o.duration_s = 1.5 * tc + 10 * dt;
  o.block_s = o.sample_s = o.duration_s;
  LammpsDeck deck = make_deck(s, o);
  if (!deck_edit_from.empty()) {
    const auto at = deck.input.find(deck_edit_from);
    if (at != std::string::npos) deck.input.replace(at, deck_edit_from.size(), deck_edit_to);
  }
  const std::string dir = fresh_directory(name);
  write_deck(deck, dir);
  run_lammps(dir, deck, LammpsRunner{});
  const auto atoms = read_final_dump(dir + "/" + kDeckFinalDump);
  LammpsCollision r;
  r.timestep_s = deck.timestep_s;
  r.collision_s = tc;
  r.steps = deck.steps;
  if (wall) {
    r.restitution = atoms.at(0).vy_m_s / speed_m_s;
  } else {
    r.restitution = (atoms.at(1).vx_m_s - atoms.at(0).vx_m_s) / speed_m_s;
  }
  std::system(("rm -rf '" + dir + "'").c_str());
  return r;
}

}  // namespace grainscale::test
