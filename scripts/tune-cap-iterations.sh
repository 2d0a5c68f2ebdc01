#!/usr/bin/env bash
# CAP's solve budget (issue 23): how many outer x inner LM iterations a cycle gets.
# CAP took TEB's 4 x 5 (teb_local_planner's no_outer_iterations, no_inner_iterations);
# BM_CapReplanCycleIterations measures the cycle of each budget. Two stages on the
# default rough suite, each fixed before it ran:
#
#   tune   on the train worlds (train.yaml, every 3rd world: 15 worlds, 75 tasks), the
#          budgets whose cycle meets issue 23's 2 ms median: 4 x 3, 3 x 3 and 2 x 5. The
#          rule of scripts/tuning-summary.py picks one: most successes, ties broken by
#          the lower mean Upsilon over the episodes every tied budget reached.
#   judge  CHOSEN (e.g. 4x3) against 4 x 5 on the test worlds (every 2nd: 28 worlds,
#          140 tasks), paired: `capbench table`'s exact McNemar test on success and
#          Wilcoxon test on Upsilon. The budget becomes CAP's default only if neither
#          shows a significant drop in success or rise in Upsilon at alpha 0.05.
#   search the line search's quadratic interpolation (cap.lm_line_search, a speed choice, no
#          outcome looked at before) against the cubic default, both 4 x 5, on the same
#          test tasks and by the same paired tests and rule as judge.
#   gradient the tilt-excess term's analytic Jacobian (cap.tilt_gradient, a speed choice, no
#          outcome looked at before) against the half-cell central differences, both 4 x 5,
#          on the same test tasks and by the same paired tests and rule as judge.
#
#   bash scripts/tune-cap-iterations.sh tune  [CAPBENCH] [OUT]   (OUT default results/tuning/cap-iterations)
#   bash scripts/tune-cap-iterations.sh judge CHOSEN [CAPBENCH] [OUT]   (OUT default build/runs/cap-iterations-judge)
#   bash scripts/tune-cap-iterations.sh search [CAPBENCH] [OUT]   (OUT default build/runs/cap-line-search)
#   bash scripts/tune-cap-iterations.sh gradient [CAPBENCH] [OUT]   (OUT default build/runs/cap-tilt-gradient)
set -euo pipefail
cd "$(dirname "$0")/.."
stage=${1:?usage: tune-cap-iterations.sh tune|judge ...}
shift
if [ "$stage" = judge ]; then
  chosen=${1:?judge needs the chosen budget, OUTERxINNER}
  shift
fi
capbench=${1:-build/release/experiments/capbench}
suite=build/suites/rough
[ -f "$suite/experiment.yaml" ] || "$capbench" suite generate suites/rough.yaml --out "$suite" --quiet

entry() {  # outer inner [KEY VALUE: one more CAP setting, named in the entry]
  local extra=${3:+, cap.$3: $4}
  echo "  - {name: cap_$1x$2${4:+_$4}, planner: cap, set: {cap.v_max: 0.8, cap.a_max: 0.5, cap.outer_iterations: $1, cap.inner_iterations: $2$extra}}"
}
header() {  # name description
  echo "# Written by scripts/tune-cap-iterations.sh from $suite."
  grep -E '^(seed|repetitions|variation|settings|global_sources):' "$suite/experiment.yaml"
  echo "name: $1"
  echo "description: $2"
}
worlds_of() { grep -E '^  - \{file: worlds/' "$1"; }
test_worlds() { worlds_of "$suite/experiment.yaml" | grep -vxF -f <(worlds_of "$suite/train.yaml") | awk '(NR - 1) % 2 == 0'; }
# Two entries on the test worlds, run and tabled with the paired tests.
paired() {  # out name description "entry args A" "entry args B"
  local out=$1 f="$suite/$2.yaml"
  {
    header "$2" "$3"
    echo "planners:"
    entry $4
    entry $5
    echo "worlds:"
    test_worlds
  } > "$f"
  "$capbench" run "$f" --out "$out" --jobs 2 --resume --no-table
  "$capbench" table "$out" --format csv-pairs --out "$out/pairs.csv"
  "$capbench" table "$out" --out "$out/table.md"
  echo "tune-cap-iterations: $out/table.md, $out/pairs.csv"
}

case "$stage" in
  tune)
    out=${2:-results/tuning/cap-iterations}
    f="$suite/tune-cap-iterations.yaml"
    {
      header cap-iterations "CAP's outer x inner LM budget, tuned on the rough suite's train worlds"
      echo "planners:"
      entry 4 3
      entry 3 3
      entry 2 5
      echo "worlds:"
      worlds_of "$suite/train.yaml" | awk '(NR - 1) % 3 == 0'
    } > "$f"
    "$capbench" run "$f" --out "$out" --jobs 2 --resume --no-table
    "$capbench" table "$out" --out "$out/table.md"
    python3 scripts/tuning-summary.py "$out" --out "$out/summary.md"
    echo "tune-cap-iterations: $out/summary.md"
    ;;
  judge)
    paired "${2:-build/runs/cap-iterations-judge}" cap-iterations-judge \
      "CAP's budget $chosen against 4 x 5 on the rough suite's test worlds, paired" "4 5" "${chosen%x*} ${chosen#*x}"
    ;;
  search)
    paired "${2:-build/runs/cap-line-search}" cap-line-search \
      "CAP's line search, quadratic against cubic, on the rough suite's test worlds, paired" \
      "4 5 lm_line_search cubic" "4 5 lm_line_search quadratic"
    ;;
  gradient)
    paired "${2:-build/runs/cap-tilt-gradient}" cap-tilt-gradient \
      "CAP's tilt-excess Jacobian, analytic against central differences, on the rough suite's test worlds, paired" \
      "4 5 tilt_gradient difference" "4 5 tilt_gradient analytic"
    ;;
  *)
    echo "tune-cap-iterations.sh: unknown stage '$stage' (tune | judge | search | gradient)" >&2
    exit 2
    ;;
esac
