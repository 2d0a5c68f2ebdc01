#!/usr/bin/env bash
# Set-up, build and run the main job on a fresh Debian 12 machine: the README's main command.
# It runs the paper's Table I experiment end to end (experiments/table1.yaml) and
# leaves the tables and figures in results/table1/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release -j2
bin=build/release/experiments/capbench

mkdir -p results/worlds
for w in worlds/hilliness.yaml worlds/forest.yaml; do
  name=$(basename "$w" .yaml)
  "$bin" world info "$w" > "results/worlds/$name.json"
done

# Runs an experiment into build/runs/NAME (time series included), resuming only a run
# that this same revision started (episodes of older code are stale), and copies the
# small outputs into results/NAME: run.json, the per-episode summary.json files and the
# tables.
rev=$(git rev-parse HEAD 2>/dev/null || echo unknown)
run_experiment() {
  local experiment=$1 name=$2
  local run_dir=build/runs/$name out=results/$name
  mkdir -p build
  # Validate the experiment file before any episode runs (exit 2 with one line if bad);
  # --resume continues an interrupted run instead of starting over.
  "$bin" run "$experiment" --out "$run_dir" --dry-run >/dev/null
  if [ -f "$run_dir/run.json" ] && ! grep -q "\"git_revision\": \"$rev\"" "$run_dir/run.json"; then
    rm -rf "$run_dir"
  fi
  "$bin" run "$experiment" --out "$run_dir" --resume --no-table
  rm -rf "$out"
  mkdir -p "$out/episodes"
  cp "$run_dir/run.json" "$out/"
  for d in "$run_dir"/episodes/*/; do
    id=$(basename "$d")
    mkdir -p "$out/episodes/$id"
    cp "$d/summary.json" "$out/episodes/$id/"
  done
  "$bin" table "$run_dir" --format csv > "$out/table.csv"
}

# The paper's Table I (experiments/table1.yaml), with the paper's numbers beside ours.
run_experiment experiments/table1.yaml table1
"$bin" table build/runs/table1 --paper --format md > results/table1/table.md
"$bin" table build/runs/table1 --paper --format csv > results/table1/table.csv
"$bin" table build/runs/table1 --format latex > results/table1/table.tex
"$bin" figures build/runs/table1 --out results/table1/figures

# The small suite (suites/rough-small.yaml): 12 generated worlds of the six families,
# 2 tasks each proved drivable by the route check, the four local planners with the
# target only; tables pooled, per split and per difficulty bin.
rm -rf build/suites/rough-small
"$bin" suite generate suites/rough-small.yaml --out build/suites/rough-small --quiet
run_experiment build/suites/rough-small/experiment.yaml rough-small
"$bin" table build/runs/rough-small --format md > results/rough-small/table.md
cp build/suites/rough-small/difficulty.md build/suites/rough-small/suite.json results/rough-small/

cat results/table1/table.md
