# Judges the TEB baseline's move to teb_local_planner's use of the global path (issue
# 21): the same TEB before (the line clamp to the goal, via points every 0.5 m, Ceres)
# and after (the defaults: the local goal 3 m ahead on the path, heading held, band
# along the path, no via points, BandLm), the tracker under the planner's limits in both,
# on Table I's task with capbench's own global sources (the faithful ones climb past
# the tip limit, where neither form can succeed), 20 paired repetitions.
#
#   capbench run experiments/checks/teb-local-goal.yaml --out runs/teb-local-goal
#   python3 scripts/tuning-summary.py runs/teb-local-goal   # paired sign test
name: teb-local-goal
description: TEB's local goal on the path against the line clamp, paired
seed: 2024
repetitions: 20
variation:
  start_xy_m: 0.10
  start_yaw_rad: 0.05
  map_noise_m: 0.01
  imu_noise_rad: 0.002
settings:
  episode.timeout_s: 90
worlds:
  - {file: ../../worlds/hilliness.yaml, tasks: [default]}
global_sources:
  - {name: hybrid_astar_capbench, source: hybrid_astar, set: {preset: capbench}}
  - {name: pf_rrt_capbench, source: pf_rrt, set: {preset: capbench}}
planners:
  - {name: teb_before, planner: teb, set: {teb.v_max: 0.8, teb.a_max: 0.5, teb.local_goal: line, teb.via_spacing: 0.5, teb.solver: ceres}}
  - {name: teb_after, planner: teb, set: {teb.v_max: 0.8, teb.a_max: 0.5}}
