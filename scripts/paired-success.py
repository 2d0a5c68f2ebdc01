#!/usr/bin/env python3
"""Paired comparison of two runs of the same design (same experiment seed, so episode k
of a cell starts from the same jittered pose in both runs).

    scripts/paired-success.py BEFORE_DIR AFTER_DIR [--out FILE]

Episodes are paired by their id (world__task__global__planner__rNN). For each local
planner and each (global source, planner) cell: the pairs, successes before and after,
the discordant pairs (b: only before reached the goal, c: only after did) and the exact
two-sided sign test on them (McNemar's exact test), which asks whether the change moved
successes one way more than chance would; then the statuses on each side. Python 3
standard library only.
"""
import argparse
import collections
import math
import sys

from capbench_summaries import emit, load_summaries


def sign_test(b, c):
    """Exact two-sided p of b vs c discordant pairs under p = 1/2."""
    n = b + c
    if n == 0:
        return 1.0
    k = min(b, c)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2.0**n
    return min(1.0, 2.0 * tail)


def statuses(episodes):
    return ", ".join(f"{s} {n}" for s, n in sorted(collections.Counter(e["status"] for e in episodes).items()))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--out")
    a = ap.parse_args()
    before, after = load_summaries(a.before), load_summaries(a.after)
    ids = sorted(set(before) & set(after))
    if not ids:
        sys.exit("no episode ids in common")
    groups = collections.OrderedDict()
    for i in ids:
        s = before[i]
        for key in ((s["planner"], "all"), (s["planner"], s["global"])):
            groups.setdefault(key, []).append(i)
    lines = [
        f"Paired episodes: {len(ids)} (only before: {len(set(before) - set(after))}, only after: {len(set(after) - set(before))})",
        "",
        "| planner | global | pairs | reached before | reached after | b (before only) | c (after only) | sign test p | statuses before | statuses after |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for (planner, glob), members in sorted(groups.items(), key=lambda kv: (kv[0][0], kv[0][1] != "all", kv[0][1])):
        sb = sum(1 for i in members if before[i]["success"])
        sa = sum(1 for i in members if after[i]["success"])
        b = sum(1 for i in members if before[i]["success"] and not after[i]["success"])
        c = sum(1 for i in members if after[i]["success"] and not before[i]["success"])
        lines.append(
            f"| {planner} | {glob} | {len(members)} | {sb} | {sa} | {b} | {c} | {sign_test(b, c):.3g} | "
            f"{statuses([before[i] for i in members])} | {statuses([after[i] for i in members])} |"
        )
    emit(lines, a.out)


if __name__ == "__main__":
    main()
