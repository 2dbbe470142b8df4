#!/usr/bin/env bash
# Installs what is missing (Debian 12 packages only), then configures and builds grainscale.
# Idempotent: a second run installs nothing and rebuilds only what changed.
# Usage: scripts/setup.sh [PRESET]   (PRESET: release (default), dev, asan, fuzz)
# clang, libclang-rt-14-dev (libFuzzer, clang's sanitizer runtimes), libomp-dev (clang's OpenMP,
# which Debian's SUNDIALS CMake package requires) and llvm (llvm-symbolizer: clang's sanitizers
# name functions with it, which tests/lsan.supp needs to match) are for the asan and fuzz presets.
# pybind11-dev, python3-pybind11, python3-dev, python3-numpy, python3-pytest and python3-matplotlib
# are for the Python module, its tests and its example (python/, docs/python.md).
set -euo pipefail
cd "$(dirname "$0")/.."
preset=${1:-release}

packages=(
  build-essential cmake pkg-config
  libsundials-dev libnlopt-cxx-dev nlohmann-json3-dev libsqlite3-dev sqlite3
  catch2 libcli11-dev libudunits2-dev python3
  pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pytest python3-matplotlib
  lammps
  clang libclang-rt-14-dev libomp-dev llvm
  clang-format clang-tidy  # scripts/check_format.sh (.clang-format), clang-tidy -p (.clang-tidy)
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -q >&2
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}" >&2
fi

cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j"$(nproc)"
