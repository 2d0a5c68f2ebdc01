# Table I's design (experiments/table1.yaml: hilliness, the hill-top task, three global
# sources x four planners x 5 repetitions, the same seed) on ground of friction 0.5
# along and across the wheels instead of the world's own 0.6. One of three files of the
# friction sweep (issue 20): scripts/mu-sweep.sh runs them and tabulates the cells.
name: table1-mu05
description: Table I on hilliness with ground mu 0.5
seed: 2024
repetitions: 5
variation:
  start_xy_m: 0.10
  start_yaw_rad: 0.05
  map_noise_m: 0.01
  imu_noise_rad: 0.002
settings:
  episode.timeout_s: 90
  ground.mu_longitudinal: 0.5
  ground.mu_lateral: 0.5
worlds:
  - {file: ../../worlds/hilliness.yaml, tasks: [default]}
global_sources:
  - {source: hybrid_astar}
  - {source: pf_rrt}
  - {source: none}
planners:
  - {planner: cap, set: {cap.v_max: 0.8, cap.a_max: 0.5}}
  - {planner: teb, set: {teb.v_max: 0.8, teb.a_max: 0.5}}
  - {planner: uneven, set: {uneven.v_max: 0.8, uneven.a_max: 0.5}}
  - {planner: putn, set: {putn.v_max: 0.8, putn.a_max: 0.5}}
