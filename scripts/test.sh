#!/usr/bin/env bash
# Set-up, build and test on a fresh Debian 12 machine: the README's test command and
# what .ci/run calls. `bash scripts/test.sh` runs the quick stage (ci: the whole normal
# suite, about 11 min from a fresh clone on 2 cores); `bash scripts/test.sh full` runs
# every stage in turn, each in its own build folder:
#   ci    the suite with warnings as errors (build/ci)
#   asan  the whole suite again under AddressSanitizer + UndefinedBehaviorSanitizer
#         (build/asan)
#   slurm scripts/slurm-test.sh: a one-node Slurm cluster started here runs the smoke
#         experiment as a job array with a dependent merge, checked against a local
#         run (needs the ci stage's binary; installs slurm-wlm and munge).
#   fuzz  every libFuzzer target (clang, build/fuzz), the experiment loader's included:
#         scripts/fuzz.sh fuzzes each for CAPBENCH_FUZZ_SECONDS (default 30).
# CAPBENCH_STAGES="ci asan" picks stages; CAPBENCH_PRESET=NAME runs that one preset's
# build and tests only (the former behaviour).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh

case "${1:-quick}" in
  quick) default_stages="ci" ;;
  full) default_stages="ci slurm asan fuzz" ;;
  *) echo "usage: bash scripts/test.sh [quick|full]" >&2; exit 2 ;;
esac
stages=${CAPBENCH_STAGES:-$default_stages}
if [ -n "${CAPBENCH_PRESET:-}" ]; then stages="$CAPBENCH_PRESET"; fi

# Sanitizer reports end the process with an error; a leak report too (exit code 23).
export ASAN_OPTIONS=${ASAN_OPTIONS:-"detect_leaks=1:halt_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1"}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-"print_stacktrace=1:halt_on_error=1"}
export LSAN_OPTIONS=${LSAN_OPTIONS:-"suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0"}

summary=()
stage_time() {  # name, start seconds
  local s=$(( $(date +%s) - $2 ))
  summary+=("$1: $((s / 60))m$((s % 60))s")
  echo "== test.sh: stage $1 took $((s / 60))m$((s % 60))s"
}

for stage in $stages; do
  t0=$(date +%s)
  echo "== test.sh: stage $stage"
  case "$stage" in
    fuzz)
      cmake --preset fuzz
      # Every fuzzer: the worlds library's and the experiment loader's (which needs every
      # library built with clang). The seeds and regressions of every target were also
      # replayed by ctest in the stages above.
      cmake --build build/fuzz -j2 --target capbench_fuzzers_all
      bash scripts/fuzz.sh build/fuzz "${CAPBENCH_FUZZ_SECONDS:-30}"
      ;;
    slurm)
      [ -x build/ci/experiments/capbench ] || { cmake --preset ci && cmake --build --preset ci -j2 --target capbench; }
      bash scripts/slurm-test.sh build/ci/experiments/capbench experiments/smoke.yaml 3
      ;;
    asan)
      cmake --preset asan
      cmake --build --preset asan -j2
      # The whole suite (issue 10). The slowest tests here are the moving-map roll-outs
      # of TEB and PUTN (about 2 min each on a loaded machine) and the smoke gate.
      ctest --test-dir build/asan --output-on-failure -j2 --timeout 900
      ;;
    *)
      cmake --preset "$stage"
      cmake --build --preset "$stage" -j2
      ctest --test-dir "build/$stage" --output-on-failure -j2 --timeout 900
      ;;
  esac
  stage_time "$stage" "$t0"
done
printf '== test.sh: %s\n' "${summary[@]}"
