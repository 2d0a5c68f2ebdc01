name: e
seed: 1
repetitions: 1
worlds:
  - {file: ../../../experiments/worlds/smoke_hill.yaml}
global_sources:
  - {source: none}
  - {plugin: not_a_plugin.so, set: {mine.spacing_m: 1}}
planners:
  - {planner: cap}
