#!/usr/bin/env bash
# Set-up, build and test on a fresh Debian 12 machine: the README's test command.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
preset=${CAPBENCH_PRESET:-ci}
cmake --preset "$preset"
cmake --build --preset "$preset" -j2
ctest --test-dir "build/$preset" --output-on-failure -j2 --timeout 600
