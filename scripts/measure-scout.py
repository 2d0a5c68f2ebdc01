#!/usr/bin/env python3
"""Open-loop driving measurements of the simulated Scout 2.0, as one markdown table.

Drives the robot with `capbench drive` on generated planes (flat and 10-38 deg) and
reduces each state log to one number or a few: speeds, yaw rate, wheel lift, sideslip,
drift while holding, climbing outcome, slip, and the same at three physics rates. The
same commands run against an old binary (tyre friction from the robot file's
sim.friction) and a new one (friction from the world's `ground:` key, detected by
`capbench config list ground` exiting 0), so two runs give a before/after table.

    scripts/measure-scout.py BINARY [--mu 0.7] [--robot-rev REV] [--out table.md] [--json raw.json]
    scripts/measure-scout.py --compare before.json after.json [--out diff.md]

Python 3 standard library only; the drives run one at a time. See measure-scout.md.
"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_ROBOT = os.path.join(ROOT, "worlds", "robots", "scout2.yaml")
SIZE = 40.0            # [m] side of every generated plane
CX, CY = SIZE / 2, SIZE / 2  # the robot starts in the middle
SIDE_ON = -math.pi / 2  # yaw with uphill (+x, azimuth 0) on the robot's left
UPHILL, DOWNHILL = 0.0, math.pi


class Drive:
    """One `capbench drive` run: the log rows, the printed JSON, or the error."""

    def __init__(self, rows=None, out=None, error=None):
        self.rows, self.out, self.error = rows or [], out or {}, error

    @property
    def event(self):
        """'' when the drive ran to the end, else 'status at T s (detail)'."""
        if self.error or self.out.get("status", "running") == "running":
            return ""
        return "%s at %.2f s (%s)" % (self.out.get("status"), self.out.get("event_time") or 0.0,
                                      self.out.get("event_detail", ""))

    def raw_event(self):
        if self.error or self.out.get("status", "running") == "running":
            return None
        return {"status": self.out.get("status"), "time": self.out.get("event_time"),
                "detail": self.out.get("event_detail")}


class Runner:
    def __init__(self, binary, mu, robot_text, tmp, verbose):
        self.binary, self.mu, self.tmp, self.verbose = binary, mu, tmp, verbose
        try:
            self.new = subprocess.run([binary, "config", "list", "ground"], stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL).returncode == 0
        except OSError:
            self.new = False  # every drive then reports the error in its cell
        # A snapshot of the robot file, so an edit during the run changes nothing.
        self.robot_file = os.path.join(tmp, "robot.yaml")
        with open(self.robot_file, "w") as f:
            f.write(robot_text)
        self.robot_arg = None
        if mu is not None and not self.new:
            self.robot_arg = os.path.join(tmp, "robot_mu.yaml")
            with open(self.robot_arg, "w") as f:
                f.write(set_sim_friction(robot_text, mu))
        self.worlds = {}
        self.count = 0

    def world(self, slope_deg):
        if slope_deg not in self.worlds:
            name = "slope%g" % slope_deg
            path = os.path.join(self.tmp, re.sub(r"[^A-Za-z0-9_-]", "_", name) + ".yaml")
            lines = [
                "name: " + re.sub(r"[^A-Za-z0-9_-]", "_", name),
                "robot: " + json.dumps(self.robot_file),
                "terrain: {generator: plane, size: [%g, %g], resolution: 0.1, slope_deg: %g, "
                "slope_azimuth_deg: 0}" % (SIZE, SIZE, slope_deg),
                "tasks: [{name: t, start: [%g, %g, 0], goal: [%g, %g]}]" % (CX, CY, CX + 5, CY),
            ]
            if self.mu is not None and self.new:
                lines.append("ground: {mu_longitudinal: %g, mu_lateral: %g}" % (self.mu, self.mu))
            with open(path, "w") as f:
                f.write("\n".join(lines) + "\n")
            self.worlds[slope_deg] = path
        return self.worlds[slope_deg]

    def drive(self, slope_deg, yaw, cmd, rate=50, hz=None):
        self.count += 1
        log = os.path.join(self.tmp, "drive%03d.csv" % self.count)
        args = [self.binary, "drive", self.world(slope_deg), "--start", "%g,%g,%.9f" % (CX, CY, yaw),
                "--cmd", cmd, "--log", log, "--rate", "%g" % rate]
        if hz is not None:
            args += ["--physics-hz", "%g" % hz]
        if self.robot_arg:
            args += ["--robot", self.robot_arg]
        if self.verbose:
            print("+ " + " ".join(args), file=sys.stderr)
        try:
            p = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True,
                               timeout=120)
        except (OSError, subprocess.TimeoutExpired) as e:
            return Drive(error=str(e))
        if p.returncode != 0:
            lines = [l for l in p.stderr.splitlines() if l.strip()] or ["exit %d, no stderr" % p.returncode]
            return Drive(error=lines[-1].strip())
        try:
            out = json.loads(p.stdout.strip().splitlines()[-1])
            with open(log) as f:
                rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
        except (ValueError, IndexError, OSError) as e:
            return Drive(error="unreadable output: %s" % e)
        return Drive(rows, out)


def set_sim_friction(text, mu):
    """The robot YAML with sim.friction set to mu (added under sim: when absent)."""
    lines = text.splitlines()
    in_sim = False
    for i, line in enumerate(lines):
        if re.match(r"^sim\s*:", line):
            in_sim = True
            sim_at = i
            continue
        if in_sim and re.match(r"^\S", line):
            in_sim = False
        m = re.match(r"^(\s+)friction\s*:", line)
        if in_sim and m:
            lines[i] = "%sfriction: %r" % (m.group(1), mu)
            return "\n".join(lines) + "\n"
    if any(re.match(r"^sim\s*:", l) for l in lines):
        lines.insert(sim_at + 1, "  friction: %r" % mu)
    else:
        lines += ["sim:", "  friction: %r" % mu]
    return "\n".join(lines) + "\n"


# ---- Reductions of a log ------------------------------------------------------

def body_velocities(rows):
    """(t_mid, forward, lateral) per log step from the pose track: the 3-D displacement
    of the chassis divided by dt, projected on the body x (forward) and y (left) axes of
    the mean attitude over the step (ZYX yaw, pitch, roll as the log gives them)."""
    out = []
    for a, b in zip(rows, rows[1:]):
        dt = b["t"] - a["t"]
        if dt <= 0:
            continue
        yaw = math.atan2(math.sin(a["yaw"]) + math.sin(b["yaw"]), math.cos(a["yaw"]) + math.cos(b["yaw"]))
        p, r = (a["pitch"] + b["pitch"]) / 2, (a["roll"] + b["roll"]) / 2
        cy, sy, cp, sp, cr, sr = math.cos(yaw), math.sin(yaw), math.cos(p), math.sin(p), math.cos(r), math.sin(r)
        d = (b["x"] - a["x"], b["y"] - a["y"], b["z"] - a["z"])
        fwd = (cp * cy, cp * sy, -sp)
        lat = (cy * sp * sr - sy * cr, sy * sp * sr + cy * cr, cp * sr)
        out.append(((a["t"] + b["t"]) / 2, sum(u * v for u, v in zip(d, fwd)) / dt,
                    sum(u * v for u, v in zip(d, lat)) / dt))
    return out


def window(vel, t0, t1=float("inf")):
    return [v for v in vel if t0 <= v[0] <= t1]


def mean(xs):
    xs = list(xs)
    return sum(xs) / len(xs) if xs else None


def unwrap(angles):
    out, prev = [], None
    for a in angles:
        if prev is None:
            out.append(a)
        else:
            d = a - prev
            d -= 2 * math.pi * round(d / (2 * math.pi))
            out.append(out[-1] + d)
        prev = a
    return out


def at(rows, t):
    """The first row at or after t (the last row when the log ends before t)."""
    for r in rows:
        if r["t"] >= t - 1e-9:
            return r
    return rows[-1]


def fmt(x, nd=3):
    return "n/a" if x is None else ("%.*f" % (nd, x))


def with_event(text, d):
    return text + ("; event: " + d.event if d.event else "")


# ---- The measurements ----------------------------------------------------------

class Table:
    def __init__(self):
        self.rows = []

    def add(self, num, name, value, data=None):
        self.rows.append({"id": num, "measurement": name, "value": value, "data": data or {}})


def straight_flat(run, hz=None):
    d = run.drive(0, 0.0, "0.8,0,6", hz=hz)
    if d.error:
        return d, None, {}
    w = window(body_velocities(d.rows), 2.0)
    vcol = mean(r["v"] for r in d.rows if r["t"] >= 2.0)
    u = mean(v[1] for v in w)
    return d, u, {"speed": u, "v_column_mean": vcol, "window_s": [2.0, d.rows[-1]["t"]]}


def pivot_flat(run, hz=None):
    d = run.drive(0, 0.0, "0,0.5,8", hz=hz)
    if d.error:
        return d, None, {}
    rows = [r for r in d.rows if r["t"] >= 2.0]
    if len(rows) < 2:
        return d, None, {}
    yaw = unwrap([r["yaw"] for r in rows])
    rate = (yaw[-1] - yaw[0]) / (rows[-1]["t"] - rows[0]["t"])
    return d, rate, {"yaw_rate": rate, "ratio": rate / 0.5, "window_s": [rows[0]["t"], rows[-1]["t"]]}


def measure(run):
    T = Table()

    # 1. Straight on flat ground.
    d, u, data = straight_flat(run)
    name = "straight 0.8 m/s, flat: mean body speed [m/s], t 2-6 s"
    T.add("1", name, d.error and "error: " + d.error or with_event(fmt(u), d), data)
    row1 = (d, u)

    # 2. Pivot on flat ground.
    d, rate, data = pivot_flat(run)
    name = "pivot omega 0.5 rad/s, flat: mean yaw rate [rad/s] (ratio to command), t 2-8 s"
    T.add("2", name, d.error and "error: " + d.error or
          with_event("%s (%s)" % (fmt(rate), fmt(rate and rate / 0.5)), d), data)
    row2 = (d, rate)

    # 3. Arc on flat ground, logged at every physics step.
    d = run.drive(0, 0.0, "0.8,1.0,8", rate=1000)
    name = "arc 0.8 m/s, omega 1.0, flat (1 kHz log): samples with a wheel off [%]; body speed min-max after 2 s [m/s]"
    if d.error:
        T.add("3", name, "error: " + d.error)
    else:
        samples = [r for r in d.rows if r["t"] > 0]
        off = sum(1 for r in samples if min(r["contact_fl"], r["contact_fr"], r["contact_rl"], r["contact_rr"]) < 0.5)
        pct = 100.0 * off / len(samples) if samples else None
        sp = [v[1] for v in window(body_velocities(d.rows), 2.0)]
        lo, hi = (min(sp), max(sp)) if sp else (None, None)
        T.add("3", name, "%s %%; %s-%s; event: %s" % (fmt(pct, 1), fmt(lo), fmt(hi), d.event or "none"),
              {"wheel_off_pct": pct, "speed_min": lo, "speed_max": hi, "event": d.raw_event()})

    # 4. Arc started side-on across a slope, turning uphill first.
    for s in (25, 30, 34):
        d = run.drive(s, SIDE_ON, "0.8,0.5,8")
        name = "arc 0.8 m/s, omega 0.5, side-on %d deg (uphill left): body speed max / mean t>=1 s [m/s]" % s
        if d.error:
            T.add("4", name, "error: " + d.error)
            continue
        vel = body_velocities(d.rows)
        hi = max((v[1] for v in vel), default=None)
        mu = mean(v[1] for v in window(vel, 1.0))
        roll0 = d.rows[0]["roll"]
        yaw = unwrap([r["yaw"] for r in d.rows])
        turned = math.degrees(yaw[-1] - yaw[0])
        note = "" if roll0 > 0 else " (warning: start roll %.1f deg, uphill not on the left)" % math.degrees(roll0)
        T.add("4", name, with_event("%s / %s; turned %.0f deg%s" % (fmt(hi), fmt(mu), turned, note), d),
              {"slope_deg": s, "speed_max": hi, "speed_mean": mu, "turned_deg": turned,
               "start_roll_deg": math.degrees(roll0), "event": d.raw_event()})

    # 5. Reversing while turning, side-on across 34 deg.
    d = run.drive(34, SIDE_ON, "-0.3,0.5,8")
    name = "reverse -0.3 m/s, omega 0.5, side-on 34 deg: min body speed [m/s]"
    if d.error:
        T.add("5", name, "error: " + d.error)
    else:
        lo = min((v[1] for v in body_velocities(d.rows)), default=None)
        T.add("5", name, with_event(fmt(lo), d), {"speed_min": lo, "event": d.raw_event()})

    # 6. Straight across a 30 deg slope, side-on.
    d = run.drive(30, SIDE_ON, "0.5,0,8")
    name = "straight 0.5 m/s, side-on 30 deg: mean sideslip (body y, + = uphill) / mean speed [m/s], t 2-8 s"
    if d.error:
        T.add("6", name, "error: " + d.error)
    else:
        w = window(body_velocities(d.rows), 2.0)
        lat, u = mean(v[2] for v in w), mean(v[1] for v in w)
        drift = math.degrees(unwrap([r["yaw"] for r in d.rows])[-1] - d.rows[0]["yaw"])
        T.add("6", name, with_event("%s / %s; heading change %.1f deg" % (fmt(lat), fmt(u), drift), d),
              {"sideslip": lat, "speed": u, "heading_change_deg": drift, "event": d.raw_event()})

    # 7. Holding at zero command.
    for s in (20, 30, 35, 38):
        for label, yaw in (("uphill", UPHILL), ("side-on", SIDE_ON)):
            d = run.drive(s, yaw, "0,0,10")
            name = "hold 10 s, %d deg, heading %s: drift over the last 8 s [m]" % (s, label)
            if d.error:
                T.add("7", name, "error: " + d.error)
                continue
            a, b = at(d.rows, 2.0), d.rows[-1]
            drift = math.sqrt(sum((b[k] - a[k]) ** 2 for k in ("x", "y", "z"))) if b["t"] >= 2.0 else None
            T.add("7", name, with_event(fmt(drift, 4) if drift is not None else "n/a (ended before 2 s)", d),
                  {"slope_deg": s, "heading": label, "drift_m": drift, "event": d.raw_event()})

    # 8. Climbing from rest.
    for s in (20, 25, 28, 30, 32, 34):
        d = run.drive(s, UPHILL, "0.8,0,6")
        name = "climb from rest, step 0.8 m/s, %d deg, 6 s: outcome, distance along slope [m], mean speed [m/s]" % s
        if d.error:
            T.add("8", name, "error: " + d.error)
            continue
        a, b = d.rows[0], d.rows[-1]
        along = (b["x"] - a["x"]) / math.cos(math.radians(s))
        elapsed = b["t"] - a["t"]
        status = d.out.get("status", "running")
        if status == "tipped_over":
            outcome = "tipped"
        elif along > 2.0:
            outcome = "climbed"
        elif along < -0.05:
            outcome = "slid back"
        else:
            outcome = "stalled"
        spd = along / elapsed if elapsed > 0 else None
        T.add("8", name, with_event("%s, %s m, %s" % (outcome, fmt(along, 2), fmt(spd)), d),
              {"slope_deg": s, "outcome": outcome, "along_m": along, "mean_speed": spd, "elapsed_s": elapsed,
               "event": d.raw_event()})

    # 9. Steady longitudinal slip when climbing.
    for s in (10, 20, 30):
        d = run.drive(s, UPHILL, "0.5,0,8")
        name = "climb 0.5 m/s, %d deg: slip 1 - speed/0.5, t 3-8 s" % s
        if d.error:
            T.add("9", name, "error: " + d.error)
            continue
        u = mean(v[1] for v in window(body_velocities(d.rows), 3.0))
        slip = None if u is None else 1 - u / 0.5
        T.add("9", name, with_event("%s (speed %s m/s)" % (fmt(slip), fmt(u)), d),
              {"slope_deg": s, "slip": slip, "speed": u, "event": d.raw_event()})

    # 10. Descending nose down.
    d = run.drive(25, DOWNHILL, "0.8,0,8")
    name = "descend 0.8 m/s, 25 deg nose down: body speed max / mean t 2-8 s [m/s]"
    if d.error:
        T.add("10", name, "error: " + d.error)
    else:
        vel = body_velocities(d.rows)
        hi = max((v[1] for v in vel), default=None)
        u = mean(v[1] for v in window(vel, 2.0))
        T.add("10", name, with_event("%s / %s" % (fmt(hi), fmt(u)), d),
              {"speed_max": hi, "speed_mean": u, "event": d.raw_event()})

    # 11. Rows 1 and 2 at three physics rates (1000 Hz: the runs above).
    vals1, vals2, txt1, txt2 = {}, {}, [], []
    for hz in (500, 1000, 2000):
        d1, u, _ = (row1[0], row1[1], None) if hz == 1000 else straight_flat(run, hz)
        d2, rate, _ = (row2[0], row2[1], None) if hz == 1000 else pivot_flat(run, hz)
        vals1[hz], vals2[hz] = u, rate
        txt1.append("error: " + d1.error if d1.error else with_event(fmt(u), d1))
        txt2.append("error: " + d2.error if d2.error else with_event(fmt(rate), d2))
    T.add("11", "row 1 at physics 500 / 1000 / 2000 Hz [m/s]", " / ".join(txt1), {"speed": vals1})
    T.add("11", "row 2 at physics 500 / 1000 / 2000 Hz [rad/s]", " / ".join(txt2), {"yaw_rate": vals2})
    return T


def cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def markdown(header, rows, columns):
    lines = [header, "", "| " + " | ".join(c for c, _ in columns) + " |",
             "|" + "|".join("---" for _ in columns) + "|"]
    for r in rows:
        lines.append("| " + " | ".join(cell(get(r)) for _, get in columns) + " |")
    return "\n".join(lines) + "\n"


def compare(a_path, b_path):
    with open(a_path) as f:
        a = json.load(f)
    with open(b_path) as f:
        b = json.load(f)
    after = {(r["id"], r["measurement"]): r["value"] for r in b["rows"]}
    keys = [(r["id"], r["measurement"]) for r in a["rows"]]
    rows = [{"id": r["id"], "measurement": r["measurement"], "before": r["value"],
             "after": after.get((r["id"], r["measurement"]), "-")} for r in a["rows"]]
    rows += [{"id": r["id"], "measurement": r["measurement"], "before": "-", "after": r["value"]}
             for r in b["rows"] if (r["id"], r["measurement"]) not in keys]
    header = "Scout open-loop measurements: before = %s, after = %s" % (a["header"], b["header"])
    return markdown(header, rows, [("#", lambda r: r["id"]), ("measurement", lambda r: r["measurement"]),
                                   ("before", lambda r: r["before"]), ("after", lambda r: r["after"])])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("binary", nargs="?", help="capbench binary")
    ap.add_argument("--mu", type=float, help="tyre-ground friction (default: the binary's own)")
    ap.add_argument("--robot-file", default=DEFAULT_ROBOT,
                    help="robot YAML the worlds name (default: %(default)s)")
    ap.add_argument("--robot-rev", metavar="REV",
                    help="take --robot-file as committed at this git revision (e.g. the old binary's commit)")
    ap.add_argument("--out", help="also write the markdown table here")
    ap.add_argument("--json", help="write the raw numbers here")
    ap.add_argument("--compare", nargs=2, metavar=("BEFORE_JSON", "AFTER_JSON"),
                    help="print a before/after table of two --json files instead of measuring")
    ap.add_argument("-v", "--verbose", action="store_true", help="echo each drive command on stderr")
    a = ap.parse_args()

    if a.compare:
        text = compare(*a.compare)
    else:
        if not a.binary:
            ap.error("give the capbench binary (or --compare)")
        if a.mu is not None and not (a.mu > 0):
            ap.error("--mu must be > 0")
        if a.robot_rev:
            rel = os.path.relpath(os.path.abspath(a.robot_file), ROOT)
            p = subprocess.run(["git", "-C", ROOT, "show", "%s:%s" % (a.robot_rev, rel)], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, universal_newlines=True)
            if p.returncode != 0:
                sys.exit("measure-scout: git show %s:%s: %s" % (a.robot_rev, rel, p.stderr.strip()))
            robot_text, robot_name = p.stdout, "%s:%s" % (a.robot_rev, rel)
        else:
            with open(a.robot_file) as f:
                robot_text = f.read()
            robot_name = a.robot_file
        t0 = time.time()
        tmp = tempfile.mkdtemp(prefix="measure-scout-")
        try:
            run = Runner(a.binary, a.mu, robot_text, tmp, a.verbose)
            table = measure(run)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        elapsed = time.time() - t0
        kind = "new (friction from the world's ground key)" if run.new else "old (friction from the robot's sim.friction)"
        mu = "default" if a.mu is None else "%g (%s)" % (a.mu, "world ground: mu_longitudinal = mu_lateral"
                                                          if run.new else "robot sim.friction")
        header = "binary `%s`, %s; mu: %s; robot `%s`" % (a.binary, kind, mu, robot_name)
        text = markdown("Scout open-loop measurements: " + header, table.rows,
                        [("#", lambda r: r["id"]), ("measurement", lambda r: r["measurement"]),
                         ("value", lambda r: r["value"])])
        if a.json:
            with open(a.json, "w") as f:
                json.dump({"header": header, "binary": a.binary, "new_binary": run.new, "mu": a.mu,
                           "robot_file": robot_name, "drives": run.count, "runtime_s": round(elapsed, 1),
                           "rows": table.rows}, f, indent=1)
                f.write("\n")
    sys.stdout.write(text)
    sys.stdout.flush()
    if not a.compare:
        print("%d drives in %.1f s" % (run.count, elapsed), file=sys.stderr)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
