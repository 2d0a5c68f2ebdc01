# The smoke experiment: the project's regression gate in CI (under a minute). CAP
# and CAP without its capsizing term, target only and with Hybrid A*, two
# repetitions each, on a small analytic hill. Its committed reference is
# results/smoke/ (summaries only):
#
#   capbench run experiments/smoke.yaml --out /tmp/smoke && capbench compare /tmp/smoke --baseline results/smoke
#
# Repetitions differ by a start pose jittered uniformly within +-0.05 m and
# +-0.05 rad (per repetition, from `seed`) and by per-episode sensor noise
# (0.005 m of map height noise, 0.001 rad of attitude noise).
name: smoke
description: CI smoke run, CAP with and without Îts capsizing term on a small hill
seed: 7
repetitions: 2
variation:
  start_xy_m: 0.05
  start_yaw_rad: 0.05
  map_noise_m: 0.005
  imu_noise_rad: 0.001
settings:
  episode.timeout_s: 30
worlds:
  - {file: worlds/smoke_hill.yaml, tasks: [flank]}
global_sources:
  - {source: hybrid_astar}
  - {source: none}
planners:
  - {planner: cap, set: {cap.v_max: 0.8, cap.a_max: 0.5}}
  - {planner: cap, name: cap_no_capsize, set: {cap.v_max: 0.8, cap.a_max: 0.5, cap.w_capsize: 0}}
