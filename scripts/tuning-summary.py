#!/usr/bin/env python3
"""The choice a tuning run makes, by the rule stated in its experiment file.

    scripts/tuning-summary.py RUN_DIR [--out FILE]

For every planner entry (one setting each): successes over all episodes, per world,
then the settings with the most successes, ties broken by the lower mean Upsilon over
the episodes that every tied setting reached (paired by world, task, global source and
repetition, so each setting is judged on the same starts). Each other setting is then
compared with the chosen one over the paired episodes: the discordant pairs (b: only
the chosen one reached the goal, c: only the other did) and the exact two-sided sign
test on them. Python 3 standard library only.
"""
import argparse
import collections

from capbench_summaries import emit, load_summaries
from importlib import import_module

sign_test = import_module("paired-success").sign_test


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--out")
    a = ap.parse_args()
    eps = load_summaries(a.run)
    # episode id: world__task__global__planner__rNN -> (world, task, global, rNN), planner
    by = collections.defaultdict(dict)
    for eid, s in eps.items():
        w, t, g, p, r = eid.split("__")
        by[p][(w, t, g, r)] = s
    planners = sorted(by)
    worlds = sorted({k[0] for p in planners for k in by[p]})
    lines = ["| setting | reached | " + " | ".join(worlds) + " | statuses |",
             "|---|---|" + "---|" * len(worlds) + "---|"]
    wins = {}
    for p in planners:
        e = by[p]
        wins[p] = sum(s["success"] for s in e.values())
        per = [f"{sum(s['success'] for k, s in e.items() if k[0] == w)}/{sum(1 for k in e if k[0] == w)}" for w in worlds]
        st = ", ".join(f"{k} {n}" for k, n in sorted(collections.Counter(s["status"] for s in e.values()).items()))
        lines.append(f"| {p} | {wins[p]}/{len(e)} | " + " | ".join(per) + f" | {st} |")
    best = max(wins.values())
    tied = [p for p in planners if wins[p] == best]
    common = set.intersection(*[{k for k, s in by[p].items() if s["success"]} for p in tied])
    ups = {p: sum(by[p][k]["metrics"]["upsilon_rad"] for k in common) / len(common) if common else float("inf")
           for p in tied}
    chosen = min(tied, key=lambda p: (ups[p], p))
    lines += ["", f"Most successes: {best} ({', '.join(tied)}); mean Upsilon over the {len(common)} episodes "
              "all of them reached: " + ", ".join(f"{p} {ups[p]:.3f}" for p in tied) + f". Chosen: **{chosen}**.", "",
              "| setting vs chosen | pairs | b (only chosen) | c (only this) | sign test p |", "|---|---|---|---|---|"]
    for p in planners:
        if p == chosen:
            continue
        keys = sorted(set(by[p]) & set(by[chosen]))
        b = sum(by[chosen][k]["success"] and not by[p][k]["success"] for k in keys)
        c = sum(by[p][k]["success"] and not by[chosen][k]["success"] for k in keys)
        lines.append(f"| {p} | {len(keys)} | {b} | {c} | {sign_test(b, c):.3g} |")
    emit(lines, a.out)


if __name__ == "__main__":
    main()
