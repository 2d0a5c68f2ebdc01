#!/usr/bin/env bash
# Regenerates README.md's settings tables (between the two markers) from the binary's
# declarations: `capbench config list --format md`. The test
# ConfigList.TheReadmeTablesAreTheGeneratedOnes fails until this has been run after a
# setting changed.
#   bash scripts/readme-settings.sh [build/release/experiments/capbench]
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${1:-build/release/experiments/capbench}
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
"$bin" config list --format md > "$tmp"
OUT="$tmp" python3 - <<'PY'
import os, pathlib
p = pathlib.Path("README.md")
s = p.read_text()
b = "<!-- capbench config list --format md: begin -->\n"
e = "<!-- capbench config list --format md: end -->"
i, j = s.index(b) + len(b), s.index(e)
out = pathlib.Path(os.environ["OUT"]).read_text()
p.write_text(s[:i] + out + s[j:])
PY
