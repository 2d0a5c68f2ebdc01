name: e
seed: 1
repetitions: 1
worlds:
  - {file: no_such_world.yaml}
global_sources:
  - {source: none}
planners:
  - {planner: cap}
