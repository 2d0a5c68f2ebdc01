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
if ! "$bin" run "$experiment" --out "$run_dir" --dry-run 2>build/table1-check.err; then
  if ! grep -q "unknown local planner" build/table1-check.err; then
    cat build/table1-check.err >&2
    exit 2
  fi
  # The baselines are not in the planner factory yet: run the rows it knows, and
  # say so (the table then lacks the other rows).
  echo "main.sh: $(cat build/table1-check.err)" >&2
  echo "main.sh: running only the planners the factory knows; the other rows of Table I are missing" >&2
  known=$(sed -n 's/.*(known: \([^)]*\)).*/\1/p' build/table1-check.err)
  experiment=build/table1-known-planners.yaml
  # Same folder depth as experiments/, so the relative world path still resolves.
  awk -v known="$known" '
    BEGIN { n = split(known, k, ", "); for (i = 1; i <= n; i++) ok[k[i]] = 1 }
    /^  - \{planner: / { p = $3; sub(",", "", p); if (!(p in ok)) next }
    { print }' experiments/table1.yaml > "$experiment"
  run_dir=build/runs/table1-known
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
