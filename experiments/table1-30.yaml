# The paper's Table I design (Section III-B): the hilliness scene, the goal on the hill
# top (the world's default task), three global path sources x four local planners x
# 5 repetitions, v_max = 0.8 m/s and a_max = 0.5 m/s^2 for every planner.
#
# How repetitions differ: each repetition k draws, from a seed derived from `seed`,
# the world, the task and k, a start pose jittered uniformly within +-0.10 m per axis
# and +-0.05 rad of heading (the same start for every planner and global source of
# that repetition), and each episode gets its own sensor-noise stream (seed derived
# from `seed` and the episode id): 1 cm of height noise in the local map and
# 0.002 rad of attitude noise on the IMU. Global paths are planned once per
# (source, repetition) on the mapped heights and shared by the four planners.
#
#   capbench run experiments/table1-30.yaml --out results/table1-30
#
# Table I's design with 30 repetitions per cell instead of the paper's 5, to say which
# of the paper's claims survive more draws (results/NOTES.md).
name: table1-30
description: Table I of the paper on worlds/hilliness.yaml, 30 repetitions per cell
seed: 2024
repetitions: 30
variation:
  start_xy_m: 0.10
  start_yaw_rad: 0.05
  map_noise_m: 0.01
  imu_noise_rad: 0.002
settings:
  episode.timeout_s: 90
worlds:
  - {file: ../worlds/hilliness.yaml, tasks: [default]}
# Hybrid A* as the paper takes it, from Uneven-Planner's front end (preset uneven;
# capbench's own search is preset capbench); PF-RRT* in PUTN's form (its default).
global_sources:
  - {source: hybrid_astar, set: {preset: uneven}}
  - {source: pf_rrt}
  - {source: none}
# Rows: CAP in the paper's form (cap.preset paper: Eq. 8 without a reserve, f_theta
# alone, TEB's weights), capbench's CAP (the reserve and the tilt-excess and rise
# terms added), capbench's CAP without its capsizing term (the ablation: it differs
# from CAP (capbench) by that term alone), and the three baselines. Every TEB-family
# row runs the same solver (BandLm), and the tracker takes each planner's limits.
planners:
  - {name: cap_paper, planner: cap, set: {cap.preset: paper, cap.v_max: 0.8, cap.a_max: 0.5}}
  - {planner: cap, set: {cap.v_max: 0.8, cap.a_max: 0.5}}
  - {name: cap_no_capsize, planner: cap, set: {cap.w_capsize: 0, cap.v_max: 0.8, cap.a_max: 0.5}}
  - {planner: teb, set: {teb.v_max: 0.8, teb.a_max: 0.5}}
  - {planner: uneven, set: {uneven.v_max: 0.8, uneven.a_max: 0.5}}
  - {planner: putn, set: {putn.v_max: 0.8, putn.a_max: 0.5}}
