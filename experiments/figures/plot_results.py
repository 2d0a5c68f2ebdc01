#!/usr/bin/python3
"""Figures of a capbench run folder (written by `capbench run`):

  roll_pitch_<world>_<task>_<global>.png   roll and pitch over time per planner, the mean
                                           over the repetitions (the paper's Fig. 9 analogue)
  trajectories_<world>_<task>_<global>.png driven paths of every repetition on the slope
                                           map, hazards (slope beyond the tip-over angle,
                                           trees) marked, global paths dashed

Usage: plot_results.py DIR [--out FOLDER] [--cell WORLD/TASK/GLOBAL]
Reads DIR/run.json, DIR/episodes/*/summary.json, timeseries.csv, global_path.csv and
DIR/maps/<world>_{slope,obstacles}.npy + <world>.json. Needs python3-matplotlib and
python3-numpy (Debian packages); run with /usr/bin/python3.
"""
import argparse
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")  # headless: no display on CI machines
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

LABELS = {"cap": "CAP (capbench)", "teb": "Teb-Planner", "uneven": "Uneven-Planner", "putn": "PUTN"}
# Table I's CAP rows named other than their planner (experiments/table1.yaml).
NAMED_LABELS = {"cap_paper": "CAP (paper)", "cap_no_capsize": "CAP without capsizing"}
GLOBAL_LABELS = {"hybrid_astar": "Hybrid A*", "pf_rrt": "PF-RRT", "none": "Target-Only",
                 "hybrid_astar_capbench": "Hybrid A* (capbench)", "pf_rrt_capbench": "PF-RRT (capbench)"}
COLORS = ["#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf"]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return {}
    return {k: np.array([float(r[k]) if r[k] != "" else np.nan for r in rows]) for k in rows[0]}


def load_run(run_dir):
    with open(os.path.join(run_dir, "run.json")) as f:
        run = json.load(f)
    episodes = []
    ep_root = os.path.join(run_dir, "episodes")
    for name in sorted(os.listdir(ep_root)):
        p = os.path.join(ep_root, name, "summary.json")
        if name.startswith(".tmp-") or not os.path.exists(p):
            continue
        with open(p) as f:
            s = json.load(f)
        s["_dir"] = os.path.join(ep_root, name)
        episodes.append(s)
    return run, episodes


def label(name, local):
    return LABELS.get(name, name) if name == local else NAMED_LABELS.get(name, name)


def cells(run, episodes):
    """(world, task, global) triples in experiment order that have episodes."""
    exp = run["experiment"]
    order = []
    for w in exp["worlds"]:
        for t in w["tasks"]:
            for g in exp["global_sources"]:
                order.append((w["name"], t["name"], g["name"]))
    present = {(e["world"], e["task"], e["global"]) for e in episodes}
    return [c for c in order if c in present]


def planners_of(run):
    return [(p["name"], p["planner"]) for p in run["experiment"]["planners"]]


def roll_pitch_figure(run, episodes, cell, out):
    world, task, glob = cell
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 5.5), sharex=True)
    t_end = 0.0
    for k, (name, local) in enumerate(planners_of(run)):
        eps = [e for e in episodes if (e["world"], e["task"], e["global"], e["planner"]) == (world, task, glob, name)]
        series = []
        for e in eps:
            p = os.path.join(e["_dir"], "timeseries.csv")
            if os.path.exists(p):
                ts = read_csv(p)
                if ts and len(ts["t"]) > 1:
                    series.append(ts)
        if not series:
            continue
        reached = sum(1 for e in eps if e.get("success"))
        t_max = max(s["t"][-1] for s in series)
        t_end = max(t_end, t_max)
        grid = np.arange(0.0, t_max + 1e-9, 0.05)
        for ax, key in zip(axes, ("roll", "pitch")):
            vals = np.full((len(series), len(grid)), np.nan)
            for i, s in enumerate(series):
                inside = grid <= s["t"][-1]
                vals[i, inside] = np.interp(grid[inside], s["t"], np.degrees(s[key]))
            # Mean over the repetitions still driving at each instant.
            with np.errstate(invalid="ignore"):
                mean = np.nanmean(vals, axis=0)
            ax.plot(grid, mean, color=COLORS[k % len(COLORS)], lw=1.4,
                    label=f"{label(name, local)} ({reached}/{len(eps)} reached)")
    for ax, key in zip(axes, ("roll", "pitch")):
        ax.set_ylabel(f"{key} [deg]")
        ax.grid(True, alpha=0.3)
        ax.axhline(0.0, color="k", lw=0.5)
    axes[0].legend(fontsize=8, loc="best")
    axes[1].set_xlabel("time [s]")
    axes[0].set_title(f"Roll and pitch, mean over repetitions: {world} / {task} / "
                      f"{GLOBAL_LABELS.get(glob, glob)}", fontsize=10)
    if t_end > 0:
        axes[1].set_xlim(0, t_end)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)


def trajectory_figure(run_dir, run, episodes, cell, out):
    world, task, glob = cell
    maps = os.path.join(run_dir, "maps")
    meta_path = os.path.join(maps, world + ".json")
    fig, ax = plt.subplots(figsize=(7.5, 6.5))
    if os.path.exists(meta_path):
        with open(meta_path) as f:
            meta = json.load(f)
        slope = np.load(os.path.join(maps, world + "_slope.npy"))
        obst = np.load(os.path.join(maps, world + "_obstacles.npy"))
        ox, oy = meta["origin"]
        res = meta["resolution"]
        ny, nx = slope.shape
        extent = [ox - res / 2, ox + (nx - 0.5) * res, oy - res / 2, oy + (ny - 0.5) * res]
        im = ax.imshow(slope, origin="lower", extent=extent, cmap="Greys", vmin=0, vmax=45)
        fig.colorbar(im, ax=ax, label="slope [deg]", shrink=0.8)
        # Hazard: steeper than the pitch tip-over angle, where some headings tip the
        # robot, and steeper than the roll tip-over angle, where every heading does.
        tip_p, tip_r = meta["pitch_tip_angle_deg"], meta["roll_tip_angle_deg"]
        haz = np.zeros(slope.shape + (4,))
        haz[slope >= tip_p] = (1.0, 0.55, 0.0, 0.45)
        haz[slope >= tip_r] = (0.85, 0.0, 0.0, 0.6)
        haz[obst > 0.5] = (0.0, 0.0, 0.0, 1.0)
        ax.imshow(haz, origin="lower", extent=extent, interpolation="nearest")
        for x, y, r in meta["trees"]:
            ax.add_patch(plt.Circle((x, y), r, color="k"))
        ax.plot([], [], color=(1.0, 0.55, 0.0), lw=6, alpha=0.6, label=f"slope > {tip_p:.0f} deg (pitch tip)")
        ax.plot([], [], color=(0.85, 0.0, 0.0), lw=6, alpha=0.7, label=f"slope > {tip_r:.0f} deg (roll tip)")
    start = goal = None
    for k, (name, local) in enumerate(planners_of(run)):
        color = COLORS[k % len(COLORS)]
        eps = [e for e in episodes if (e["world"], e["task"], e["global"], e["planner"]) == (world, task, glob, name)]
        first = True
        for e in eps:
            start, goal = e["start"], e["goal"]
            gp = os.path.join(e["_dir"], "global_path.csv")
            if k == 0 and os.path.exists(gp):
                g = read_csv(gp)
                if g:
                    ax.plot(g["x"], g["y"], "--", color="#444444", lw=0.8)
            p = os.path.join(e["_dir"], "timeseries.csv")
            if not os.path.exists(p):
                continue
            ts = read_csv(p)
            if not ts:
                continue
            ax.plot(ts["x"], ts["y"], color=color, lw=1.0, alpha=0.85, label=label(name, local) if first else None)
            first = False
            if not e.get("success"):
                ax.plot(ts["x"][-1], ts["y"][-1], "x", color=color, ms=8, mew=2)
    if start is not None:
        ax.plot(start[0], start[1], "o", color="#00aa00", ms=8, label="start")
        ax.plot(goal[0], goal[1], "*", color="#ffcc00", mec="k", ms=14, label="goal")
    ax.plot([], [], "--", color="#444444", lw=0.8, label="global path")
    ax.plot([], [], "x", color="k", label="episode failed")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    ax.legend(fontsize=7, loc="upper left")
    ax.set_title(f"Trajectories: {world} / {task} / {GLOBAL_LABELS.get(glob, glob)}", fontsize=10)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir")
    ap.add_argument("--out", default=None)
    ap.add_argument("--cell", default=None, help="WORLD/TASK/GLOBAL of the roll-pitch figure (default: the first)")
    a = ap.parse_args()
    out = a.out or os.path.join(a.dir, "figures")
    os.makedirs(out, exist_ok=True)
    run, episodes = load_run(a.dir)
    all_cells = cells(run, episodes)
    if not all_cells:
        print("plot_results.py: no episodes in " + a.dir, file=sys.stderr)
        return 2
    if a.cell:
        parts = tuple(a.cell.split("/"))
        if parts not in all_cells:
            print(f"plot_results.py: --cell {a.cell}: no such cell (have: "
                  + ", ".join("/".join(c) for c in all_cells) + ")", file=sys.stderr)
            return 2
        rp_cells = [parts]
    else:
        rp_cells = [all_cells[0]]
    written = []
    for c in rp_cells:
        path = os.path.join(out, "roll_pitch_" + "_".join(c) + ".png")
        roll_pitch_figure(run, episodes, c, path)
        written.append(path)
    for c in all_cells:
        path = os.path.join(out, "trajectories_" + "_".join(c) + ".png")
        trajectory_figure(a.dir, run, episodes, c, path)
        written.append(path)
    for p in written:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
