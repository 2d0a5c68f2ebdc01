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

# The full run (time series included) stays in build/; results/table1 gets the small
# outputs: tables, figures, run.json and the per-episode summary.json files.
experiment=experiments/table1.yaml
run_dir=build/runs/table1
mkdir -p build
# Validate the experiment file before any episode runs (exit 2 with one line if bad);
# --resume continues an interrupted run instead of starting over.
"$bin" run "$experiment" --out "$run_dir" --dry-run >/dev/null
# Resume only a run that this same revision started: episodes of older code are stale.
rev=$(git rev-parse HEAD 2>/dev/null || echo unknown)
if [ -f "$run_dir/run.json" ] && ! grep -q "\"git_revision\": \"$rev\"" "$run_dir/run.json"; then
  rm -rf "$run_dir"
fi
"$bin" run "$experiment" --out "$run_dir" --resume --no-table

out=results/table1
rm -rf "$out"
mkdir -p "$out/episodes"
cp "$run_dir/run.json" "$out/"
for d in "$run_dir"/episodes/*/; do
  id=$(basename "$d")
  mkdir -p "$out/episodes/$id"
  cp "$d/summary.json" "$out/episodes/$id/"
done
"$bin" table "$run_dir" --paper --format md > "$out/table.md"
"$bin" table "$run_dir" --paper --format csv > "$out/table.csv"
"$bin" table "$run_dir" --format latex > "$out/table.tex"
"$bin" figures "$run_dir" --out "$out/figures"
cat "$out/table.md"
