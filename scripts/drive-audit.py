#!/usr/bin/env python3
"""How a run's robot drove: overspeed and the tilt at its tip-overs.

    scripts/drive-audit.py RUN_DIR [RUN_DIR ...]

For each run folder (episodes/*/summary.json and timeseries.csv): the episodes whose
body speed exceeded 1.2 and 1.5 m/s (commands are capped at the planners' 0.8 m/s),
the fastest speed seen, and the tip-overs that ended at a tilt under 15 deg (a capsize
passes the tip angles, about 32-40 deg: these are mislabelled events). One markdown
row per run.
"""
import argparse
import csv
import math
import pathlib

from capbench_summaries import emit, load_summaries


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+")
    a = ap.parse_args()
    lines = [
        "| run | episodes | speed > 1.2 m/s | speed > 1.5 m/s | fastest [m/s] | tipped_over | of them under 15 deg of tilt |",
        "|---|---|---|---|---|---|---|",
    ]
    for run in a.runs:
        summaries = load_summaries(run)
        over12 = over15 = tipped = low = 0
        fastest = 0.0
        for eid, s in summaries.items():
            series = pathlib.Path(run) / "episodes" / eid / "timeseries.csv"
            vmax, tilt_end = 0.0, None
            if series.exists():
                with open(series) as fh:
                    for row in csv.DictReader(fh):
                        vmax = max(vmax, abs(float(row["v"])))
                        roll, pitch = float(row["roll"]), float(row["pitch"])
                        tilt_end = math.degrees(math.acos(max(-1.0, min(1.0, math.cos(roll) * math.cos(pitch)))))
            over12 += vmax > 1.2
            over15 += vmax > 1.5
            fastest = max(fastest, vmax)
            if s["status"] == "tipped_over":
                tipped += 1
                low += tilt_end is not None and tilt_end < 15.0
        lines.append(f"| {run} | {len(summaries)} | {over12} | {over15} | {fastest:.2f} | {tipped} | {low} |")
    emit(lines)


if __name__ == "__main__":
    main()
