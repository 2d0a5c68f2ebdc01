#!/usr/bin/env bash
# Set-up, build and run the main job on a fresh Debian 12 machine: the README's main command.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release -j2
bin=build/release/experiments/capbench
# Until the experiment runner lands: generate and describe the built-in worlds.
mkdir -p results/worlds
for w in worlds/hilliness.yaml worlds/forest.yaml; do
  name=$(basename "$w" .yaml)
  "$bin" world info "$w" | tee "results/worlds/$name.json"
done
