#!/usr/bin/env python3
"""Whether the paper's three claims about Table I hold in a run, and how firmly.

    scripts/claims.py TABLE_CSV [--cap NAME] [--out FILE]

TABLE_CSV is `capbench table RUN --format csv` (one row per cell: successes, mean
Upsilon and T over the successful repetitions with their 95 % bootstrap intervals).
NAME is the CAP row to judge (default cap, i.e. CAP (capbench); cap_paper for the
paper's form). For each claim and column the verdict is

  established  the claim holds and the intervals do not overlap (or, for success
               claims, the Wilson 95 % intervals of the success rates do not);
  holds        the claim holds on the means or counts, but the intervals overlap;
  fails        it does not hold (a planner with no success has no Upsilon or T and
               does not count against a claim about them).

C1: CAP has the lowest Upsilon in every column. C2: with the target only, CAP
succeeds and the others fail. C3: TEB has the shortest T with a global path. Python 3
standard library only.
"""
import argparse
import csv
import math

from capbench_summaries import emit


def wilson(k, n, z=1.959963984540054):
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def lowest(rows, who, metric):
    """Verdict of `who` having the lowest mean `metric` among rows with successes."""
    have = [r for r in rows if int(r["successes"]) > 0]
    me = next((r for r in have if r["planner"] == who), None)
    if me is None:
        return "fails", f"{who} never succeeded"
    others = [r for r in have if r is not me]
    if not others:
        return "holds", "no other planner succeeded"
    m = float(me[f"{metric}_mean"])
    best_other = min(others, key=lambda r: float(r[f"{metric}_mean"]))
    if m > float(best_other[f"{metric}_mean"]):
        return "fails", f"{best_other['planner']} {float(best_other[metric + '_mean']):.3f} < {m:.3f}"
    sep = all(float(me[f"{metric}_ci_hi"]) < float(r[f"{metric}_ci_lo"]) for r in others)
    return ("established" if sep else "holds"), f"{m:.3f} vs next {best_other['planner']} " \
        f"{float(best_other[metric + '_mean']):.3f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("table_csv")
    ap.add_argument("--cap", default="cap")
    ap.add_argument("--out")
    a = ap.parse_args()
    with open(a.table_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:  # the csv's unit suffixes off, so metrics read as upsilon_mean, time_ci_lo, ...
        for k in list(r):
            for u in ("_rad", "_s"):
                if k.endswith(u) and (k.startswith("upsilon_") or k.startswith("time_")):
                    r[k[: -len(u)]] = r[k]
    cols = sorted({r["global"] for r in rows}, key=lambda g: (g == "none", g))
    # Rows judged: the chosen CAP row and the three baselines (CAP's other rows are
    # ablations, not the paper's competitors).
    judged = {a.cap, "teb", "uneven", "putn"}
    lines = ["| claim | column | verdict | detail |", "|---|---|---|---|"]
    for g in cols:
        cell = [r for r in rows if r["global"] == g and r["planner"] in judged]
        v, d = lowest(cell, a.cap, "upsilon")
        lines.append(f"| C1 lowest Upsilon | {g} | {v} | {d} |")
    tgt = [r for r in rows if r["global"] == "none" and r["planner"] in judged]
    me = next(r for r in tgt if r["planner"] == a.cap)
    k, n = int(me["successes"]), int(me["episodes"])
    lo, hi = wilson(k, n)
    parts, verdict = [f"{a.cap} {k}/{n} [{lo:.2f}, {hi:.2f}]"], "holds" if k > 0 else "fails"
    sep = k > 0
    for r in tgt:
        if r is me:
            continue
        kr, nr = int(r["successes"]), int(r["episodes"])
        lo_r, hi_r = wilson(kr, nr)
        parts.append(f"{r['planner']} {kr}/{nr} [{lo_r:.2f}, {hi_r:.2f}]")
        if kr > 0:
            verdict = "fails"
        if not hi_r < lo:
            sep = False
    if verdict == "holds" and sep:
        verdict = "established"
    lines.append(f"| C2 target only: CAP succeeds, others fail | none | {verdict} | {'; '.join(parts)} |")
    for g in cols:
        if g == "none":
            continue
        cell = [r for r in rows if r["global"] == g and r["planner"] in judged]
        v, d = lowest(cell, "teb", "time")
        lines.append(f"| C3 TEB shortest T | {g} | {v} | {d} |")
    emit(lines, a.out)


if __name__ == "__main__":
    main()
