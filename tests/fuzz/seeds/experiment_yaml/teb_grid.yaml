name: fuzz_seed
seed: 3
repetitions: 3
variation: {start_xy_m: 0.1, start_yaw_rad: 0.02}
settings: {episode.timeout_s: 20, sim.map_noise_m: 0.0}
worlds:
  - {file: worlds/smoke_hill.yaml, tasks: [default]}
global_sources:
  - {source: none, name: direct}
  - {source: pf_rrt}
planners:
  - {planner: teb}
  - {planner: cap, name: cap_paper, set: {cap.model: paper}}
