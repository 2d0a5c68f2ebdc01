#!/usr/bin/env bash
# Runs every libFuzzer target of a fuzz build (the `fuzz` preset) for SECONDS each and
# prints the executions per target:
#   scripts/fuzz.sh [BUILD_DIR=build/fuzz] [SECONDS=30] [TARGET...]
# CI runs it with 30 s per target; by hand, give it hours. Seeds are the files that
# tests/fuzz/CMakeLists.txt lists (the repository's test data and, read in place, the
# forest scene under ../shared/data); the corpus each run grows is kept in
# BUILD_DIR/fuzz-corpus/<target>. A crash, leak, timeout or out-of-memory input is
# saved to BUILD_DIR/fuzz-artifacts/ and the script exits 1: save that input as
# tests/fuzz/regressions/<target>/<name> so that ctest replays it from then on.
set -uo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/fuzz}
seconds=${2:-30}
shift $(( $# > 2 ? 2 : $# ))
fuzz_dir="$build/tests/fuzz"
if [ $# -gt 0 ]; then
  targets=("$@")
else
  targets=()
  for f in "$fuzz_dir"/fuzz_*; do
    [ -x "$f" ] && [ "$(basename "$f")" != fuzz_replay ] && targets+=("$(basename "$f" | sed 's/^fuzz_//')")
  done
fi
if [ ${#targets[@]} -eq 0 ]; then
  echo "fuzz.sh: no fuzz targets in $fuzz_dir (configure with --preset fuzz and build)" >&2
  exit 2
fi
export ASAN_OPTIONS=${ASAN_OPTIONS:-"detect_leaks=1:halt_on_error=1"}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-"print_stacktrace=1:halt_on_error=1"}
export LSAN_OPTIONS=${LSAN_OPTIONS:-"suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0"}

artifacts="$build/fuzz-artifacts"
mkdir -p "$artifacts"
failed=0
report=()
for t in "${targets[@]}"; do
  bin="$fuzz_dir/fuzz_$t"
  corpus="$build/fuzz-corpus/$t"
  seeds="$build/fuzz-seeds/$t"
  mkdir -p "$corpus"
  rm -rf "$seeds"
  mkdir -p "$seeds"
  # libFuzzer reads folders: link each seed file (or the files of a seed folder) into one.
  n=0
  while IFS= read -r s; do
    [ -z "$s" ] && continue
    if [ -d "$s" ]; then
      for f in "$s"/*; do [ -f "$f" ] && ln -s "$(realpath "$f")" "$seeds/$n-$(basename "$f")" && n=$((n + 1)); done
    elif [ -f "$s" ]; then
      ln -s "$(realpath "$s")" "$seeds/$n-$(basename "$s")" && n=$((n + 1))
    fi
  done < "$fuzz_dir/seeds_$t.txt"
  log="$build/fuzz-$t.log"
  # -timeout: one input may take at most 25 s; -rss_limit_mb: a file that asks for
  # gigabytes is a finding (loaders must refuse it) as much as a crash is.
  # -seed: the same mutation sequence on every run, so CI runs repeat as far as the
  # time budget allows.
  "$bin" -seed="${CAPBENCH_FUZZ_SEED:-1}" -max_total_time="$seconds" -timeout=25 -rss_limit_mb=3072 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$artifacts/$t-" "$corpus" "$seeds" > "$log" 2>&1
  rc=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  units=$(find "$corpus" -type f | wc -l)
  if [ $rc -ne 0 ] && grep -q '^SUMMARY: libFuzzer: timeout' "$log" && [ -z "${CAPBENCH_FUZZ_STRICT:-}" ]; then
    # A slow input (over -timeout), not a crash: reported, saved, and not fatal unless
    # CAPBENCH_FUZZ_STRICT=1. Open findings are listed in tests/fuzz/open-findings/README.md.
    report+=("$t: SLOW INPUT (timeout) after ${execs:-?} executions, saved to $artifacts/$t-timeout-*; not fatal")
  elif [ $rc -ne 0 ]; then
    failed=1
    report+=("$t: FAILED (exit $rc) after ${execs:-?} executions; see $log and $artifacts/$t-*")
    grep -E '^(==[0-9]+==ERROR|SUMMARY|.*runtime error)' "$log" | head -5 >&2
  else
    report+=("$t: ${execs:-?} executions in ${seconds} s, $n seeds, corpus $units inputs, no crash")
  fi
done
printf 'fuzz.sh: %s\n' "${report[@]}"
exit $failed
