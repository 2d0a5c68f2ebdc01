name: e
seed: 1
repetitions: 1
settings: {ground.mu_lateral: -0.2}
worlds:
  - {file: ../../../experiments/worlds/smoke_hill.yaml}
global_sources:
  - {source: none}
planners:
  - {planner: cap}
