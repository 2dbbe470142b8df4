#!/bin/bash
# Checks that the include graph of the library (include/grainscale, src), the CLI (cli) and the
# build tools (tools) only points down the layers of the code (issue 14):
#   core < physics < materials (record < table < formats < database) < scaling < resolver
#   < planning/calibration/reports < verification (LAMMPS) < CLI
# A file may include a header of its own layer or of a lower one. In addition the scaling layer
# (units, effects, scene, similarity) may use the material record but not the database, its
# table or its formats: scene files resolve material names only through grainscale/resolver.hpp.
# Every file must have a layer here (a new file fails until it is placed). Prints each offending
# arrow; exit 1 when there is one. Usage: scripts/check_include_layers.sh [REPO_DIR]
set -u
cd "${1:-$(dirname "$0")/..}" || exit 2

declare -A rank
layer() {  # rank, module names (file names without directory and extension)
  local r=$1
  shift
  for m in "$@"; do rank[$m]=$r; done
}
layer 10 error numeric_format file_output input_file terminal_text validation \
         json_checked json_values csv signal_cleanup sqlite_handles sundials_handles \
         udunits_handles small_vector_ops name_key version
layer 20 contact collision rk_table creep_manifold collision_reference master_curve master_curve_layout \
         master_curve_generator master_curve_table verlet accuracy limits collision_report
layer 30 material material_names fluids measurements lab_data
layer 31 material_table shipped_materials shipped_materials_db
layer 32 material_formats embed_materials_db
layer 33 material_database
layer 34 material_reports
layer 35 materials  # the umbrella header, for code outside the library
layer 40 units units_detail effects scene similarity similarity_report
layer 50 resolver
layer 60 matcher matcher_detail plan plan_limits default_plan_scene report calibration calibration_data \
         calibration_report fit_shipped_damping
layer 70 lammps density_profile
layer 80 main cli_support commands accuracy_command collide_command fit_damping_command \
         match_command materials_command plan_command scale_command simulate_command

# What the scaling layer must not include although it lies below it.
no_database_below_resolver() {  # from-rank, to-rank
  [[ $1 -eq 40 && $2 -ge 31 && $2 -le 35 ]]
}

status=0
while IFS= read -r file; do
  name=$(basename "$file")
  name=${name%%.*}
  from=${rank[$name]:-}
  if [[ -z $from ]]; then
    echo "NO LAYER $file (add it to scripts/check_include_layers.sh)"
    status=1
    continue
  fi
  while IFS= read -r target; do
    tname=$(basename "$target")
    tname=${tname%%.*}
    to=${rank[$tname]:-}
    if [[ -z $to ]]; then
      echo "NO LAYER $file -> $target"
      status=1
    elif ((to > from)); then
      echo "UPWARD $file (layer $from) -> $target (layer $to)"
      status=1
    elif no_database_below_resolver "$from" "$to"; then
      echo "SCALING USES THE DATABASE $file -> $target (only grainscale/resolver.hpp may)"
      status=1
    fi
  done < <(sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$file")
done < <(find include/grainscale src cli tools -type f \( -name '*.hpp' -o -name '*.cpp' -o -name '*.in' \) | sort)

if ((status == 0)); then
  echo "include layers: every arrow points down ($(find include/grainscale src cli tools -type f \
    \( -name '*.hpp' -o -name '*.cpp' -o -name '*.in' \) | wc -l) files)"
fi
exit $status
