# A small suite of the same families and experiment (suites/rough.yaml) for the main job:
# 2 worlds per family, 2 tasks each, on its own seed: 12 worlds x 2 tasks x 4 planners
# = 96 episodes.
#
#   capbench suite generate suites/rough-small.yaml --out build/suites/rough-small
base: rough.yaml
name: rough-small
seed: 7
tasks_per_world: 2
worlds_per_family: 2
