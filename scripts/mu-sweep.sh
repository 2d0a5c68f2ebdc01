#!/usr/bin/env bash
# Table I against the ground's friction (issue 20): runs experiments/mu-sweep/*.yaml
# (mu 0.5, 0.7, 0.9) into OUT/mu05 ..., copies their summaries, run.json and tables to
# results/mu-sweep/, and tabulates them beside Table I itself (the world's mu 0.6,
# results/table1) in results/mu-sweep/table.md.
#
#   bash scripts/mu-sweep.sh [CAPBENCH] [OUT]     (defaults: build/release/experiments/capbench, build/runs/mu-sweep)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/release/experiments/capbench}
out=${2:-build/runs/mu-sweep}
dirs=()
for f in experiments/mu-sweep/table1-mu0*.yaml; do
  name=$(basename "$f" .yaml)
  mu=${name#table1-}
  "$bin" run "$f" --out "$out/$mu" --jobs 2 --quiet --no-table
  mkdir -p "results/mu-sweep/$mu/episodes"
  cp "$out/$mu/run.json" "results/mu-sweep/$mu/"
  for e in "$out/$mu"/episodes/*/; do
    id=$(basename "$e")
    mkdir -p "results/mu-sweep/$mu/episodes/$id"
    cp "$e/summary.json" "results/mu-sweep/$mu/episodes/$id/"
  done
  "$bin" table "$out/$mu" --format md > "results/mu-sweep/$mu/table.md"
  dirs+=("results/mu-sweep/$mu")
done
python3 scripts/mu-sweep.py results/table1 "${dirs[@]}" --out results/mu-sweep/table.md
