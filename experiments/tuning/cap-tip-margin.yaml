# The tuning experiment behind CAP's defaults (docs/fidelity.md, "Tuning"): the
# stability reserve cap.tip_margin and the segment-rise term, chosen on worlds and
# tasks that are NOT Table I's (hilliness's default task is left out): hilliness's
# other three tasks, the forest world's three, and a generated steep hill's two, under
# the same three global path sources and Table I's limits. Table I's task is used
# only for the final run (experiments/table1.yaml).
#
#   capbench run experiments/tuning/cap-tip-margin.yaml --out results/tuning/cap-tip-margin
#   python3 scripts/tuning-summary.py results/tuning/cap-tip-margin
#
# The rule, fixed before the run: the setting with the most successes over all
# episodes; ties broken by the lower mean Upsilon over the episodes every tied
# setting reached.
name: cap-tip-margin
description: CAP's stability reserve and rise term tuned off Table I's task
seed: 4711
repetitions: 2
variation:
  start_xy_m: 0.10
  start_yaw_rad: 0.05
  map_noise_m: 0.01
  imu_noise_rad: 0.002
settings:
  episode.timeout_s: 90
worlds:
  - {file: ../../worlds/hilliness.yaml, tasks: [from_south_east, valley, north_run]}
  - {file: ../../worlds/forest.yaml, tasks: [default, diagonal, south_north]}
  - {file: worlds/steep_hill.yaml, tasks: [shoulder, across]}
# Hybrid A* as the paper takes it, from Uneven-Planner's front end (preset uneven;
# capbench's own search is preset capbench); PF-RRT* in PUTN's form (its default).
global_sources:
  - {source: hybrid_astar, set: {preset: uneven}}
  - {source: pf_rrt}
  - {source: none}
planners:
  - {name: margin_000, planner: cap, set: {cap.tip_margin: 0.0, cap.v_max: 0.8, cap.a_max: 0.5}}
  - {name: margin_015, planner: cap, set: {cap.tip_margin: 0.15, cap.v_max: 0.8, cap.a_max: 0.5}}
  - {name: margin_025, planner: cap, set: {cap.tip_margin: 0.25, cap.v_max: 0.8, cap.a_max: 0.5}}
  - {name: margin_035, planner: cap, set: {cap.tip_margin: 0.35, cap.v_max: 0.8, cap.a_max: 0.5}}
  - {name: margin_035_norise, planner: cap, set: {cap.tip_margin: 0.35, cap.w_segment_rise: 0, cap.v_max: 0.8, cap.a_max: 0.5}}
