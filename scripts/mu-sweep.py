#!/usr/bin/env python3
"""Table I's cells against the ground's friction.

    scripts/mu-sweep.py RUN_DIR [RUN_DIR ...] [--out FILE]

Each RUN_DIR is a `capbench run` output folder (episodes/*/summary.json) of one ground
friction, e.g. the three experiments of experiments/mu-sweep/ and Table I itself. The
friction of a run is read from its summaries (config.ground). Prints one markdown table:
a row per (global source, local planner) cell, a column per friction, each entry the
successes out of the repetitions and the failure statuses, then the mean Upsilon and T
of the successful episodes.
"""
import argparse
import collections
import sys

from capbench_summaries import emit, load_summaries


def load(run_dir):
    runs = list(load_summaries(run_dir).values())
    mus = {(s["config"]["ground"]["mu_longitudinal"], s["config"]["ground"]["mu_lateral"]) for s in runs}
    if len(mus) != 1:
        sys.exit(f"{run_dir}: episodes of more than one ground friction: {sorted(mus)}")
    return mus.pop(), runs


def cell_text(episodes):
    ok = [e for e in episodes if e["success"]]
    fails = collections.Counter(e["status"] for e in episodes if not e["success"])
    text = f"{len(ok)}/{len(episodes)}"
    if fails:
        text += " (" + ", ".join(f"{n} {s}" for s, n in sorted(fails.items())) + ")"
    if ok:
        ups = sum(e["metrics"]["upsilon_rad"] for e in ok) / len(ok)
        t = sum(e["metrics"]["time_to_goal_s"] for e in ok) / len(ok)
        text += f"; {ups:.3f} rad, {t:.1f} s"
    return text


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--out")
    a = ap.parse_args()
    columns = sorted((load(d) for d in a.runs), key=lambda c: c[0])
    cells = []
    for _, runs in columns:
        for s in runs:
            key = (s["global"], s["planner"])
            if key not in cells:
                cells.append(key)
    head = ["global", "planner"] + [f"mu {m[0]:g}" + ("" if m[0] == m[1] else f"/{m[1]:g}") for m, _ in columns]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for g, p in cells:
        row = [g, p]
        for _, runs in columns:
            row.append(cell_text([s for s in runs if (s["global"], s["planner"]) == (g, p)]))
        lines.append("| " + " | ".join(row) + " |")
    totals = ["all", ""]
    for _, runs in columns:
        totals.append(f"{sum(1 for s in runs if s['success'])}/{len(runs)}")
    lines.append("| " + " | ".join(totals) + " |")
    emit(lines, a.out)


if __name__ == "__main__":
    main()
