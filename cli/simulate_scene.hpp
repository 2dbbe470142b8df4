// The simulation scene file of `grainscale simulate` (examples/inclined_plane.json) and its mapping
// onto the LAMMPS layer's input struct. This is the seam to the scene module (branch `scene`):
// once merged, a Scene maps onto GranularSystem + RunOptions here, in a few lines.
#pragma once

#include <string>

#include "grainscale/lammps.hpp"

namespace grainscale::cli {

struct SimulationScene {
  std::string name;
  GranularSystem system;  ///< the original system
  RunOptions run;         ///< in the original system's units
  double alpha = 16.0;    ///< lab.alpha
};

/// Reads the scene (SI numbers). Unknown keys and bad values are InputErrors naming the file and
/// the JSON pointer.
SimulationScene read_simulation_scene(const std::string& path);

}  // namespace grainscale::cli
