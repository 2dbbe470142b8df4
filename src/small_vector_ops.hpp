// Private: faster N_Vector operations for the collision solver's 4-element serial vectors.
//
// The profile of a CVODE Adams solve (docs/PERFORMANCE.md) spends about 60% of its instructions
// in the generic serial vector kernels, each of which pays for special-case dispatch and a
// general loop to add four numbers. These replacements keep the serial vector's data layout
// (so N_VGetArrayPointer, the dense linear solver and cloning keep working) and only swap the
// hot operations for fixed-length loops. Clones inherit the operation table.
#pragma once

#include <nvector/nvector_serial.h>

namespace grainscale::detail {

/// Installs the fixed-length operations on `v`, which must be a serial vector of length `kLength`.
void install_small_vector_ops(N_Vector v);

constexpr sunindextype kSmallVectorLength = 4;

}  // namespace grainscale::detail
