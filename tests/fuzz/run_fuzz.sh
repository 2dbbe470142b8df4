#!/usr/bin/env bash
# Bounded fuzzing: runs each libFuzzer target of the fuzz build for SECONDS, at most JOBS at a time,
# starting from the committed seed corpus (tests/fuzz/corpus/<target>/, read-only) plus a scratch
# corpus under WORKDIR. Crash, leak and timeout inputs are written to WORKDIR/<target>-*.
# Prints one summary line per target (executions, coverage, features) and exits 1 if any target
# found something.
# -r: reproducible (what CI runs): libFuzzer's seed is fixed (-seed=1) and each target stops after
#   a fixed number of inputs (RUNS below, about 60 s each on one core of the CI machine), so the
#   same commit fuzzes the same inputs everywhere: a finding in CI is found by the same command
#   locally, before pushing. SECONDS still caps each target; a slower machine then runs a prefix
#   of the same sequence.
# Usage: tests/fuzz/run_fuzz.sh [-r] [-t SECONDS] [-j JOBS] [-w WORKDIR] [-b BUILD_DIR] [TARGET...]
#   TARGETS: scene materials units collision (default: all)
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
seconds=60 jobs=2 workdir="" build="$here/../../build/fuzz" reproducible=0
# Inputs per target for -r (measured in docs/ROBUSTNESS.md: about 60 s each).
declare -A RUNS=([scene]=400000 [materials]=350000 [units]=800000 [collision]=20000)
while getopts "rt:j:w:b:" opt; do
  case $opt in
    r) reproducible=1 ;; t) seconds=$OPTARG ;; j) jobs=$OPTARG ;; w) workdir=$OPTARG ;; b) build=$OPTARG ;;
    *) sed -n '2,15p' "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
targets=("$@")
((${#targets[@]})) || targets=(scene materials units collision)
[ -n "$workdir" ] || workdir=$(mktemp -d "${TMPDIR:-/tmp}/grainscale-fuzz-XXXXXX")
mkdir -p "$workdir"

export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:allocator_may_return_null=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$here/../lsan.supp:print_suppressions=0"

run_one() {
  local t=$1 bin="$build/tests/fuzz/fuzz_$1"
  [ -x "$bin" ] || { echo "fuzz: $bin missing (cmake --preset fuzz && cmake --build --preset fuzz)" >&2; return 1; }
  mkdir -p "$workdir/$t"
  local fixed=()
  ((reproducible)) && fixed=(-seed=1 -runs="${RUNS[$t]}")
  # -timeout: one input running longer than 10 s is a hang; -rss_limit_mb: a runaway allocation.
  nice "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "${fixed[@]}" \
    -artifact_prefix="$workdir/$t-" "$workdir/$t" "$here/corpus/$t" >"$workdir/$t.log" 2>&1
}

pids=() names=()
for t in "${targets[@]}"; do
  while (($(jobs -rp | wc -l) >= jobs)); do wait -n; done
  run_one "$t" &
  pids+=($!) names+=("$t")
done
status=0
for i in "${!pids[@]}"; do
  t=${names[$i]}
  if wait "${pids[$i]}"; then result=ok; else result=FOUND; status=1; fi
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$workdir/$t.log" | awk '{print $2}')
  last=$(grep -E '^#[0-9]+' "$workdir/$t.log" | tail -1 | grep -oE 'cov: [0-9]+ ft: [0-9]+ corp: [0-9]+/[0-9a-zA-Z]+')
  limit="${seconds}s"
  ((reproducible)) && limit="seed 1, ${RUNS[$t]} inputs or ${seconds}s"
  took=$(grep -o 'Done [0-9]* runs in [0-9]* second' "$workdir/$t.log" | awk '{print $5 "s"}')
  printf 'fuzz %-10s %-5s %s  took %s  executions %s  %s\n' "$t" "$result" "$limit" "${took:-?}" "${execs:-?}" "${last:-}"
  if [ "$result" = FOUND ]; then
    grep -E 'contract broken|ERROR:|SUMMARY:|Test unit written' "$workdir/$t.log" | head -8 | sed 's/^/    /'
  fi
done
echo "fuzz: logs and corpora in $workdir"
exit $status
