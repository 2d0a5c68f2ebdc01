# The paper's "forest" scene: undulating ground (up to about 25 deg), a few steep
# mounds, and trees scattered with a minimum spacing; rows of trees cross the
# tasks' straight lines, so the robot has to weave between them.
name: forest
description: undulating forest floor with trees and steep mounds
robot: robots/scout2.yaml
# Tyre-ground friction, rubber on soil: 0.5-0.65 (docs/scout2-facts.md, section 3).
ground: {mu_longitudinal: 0.6, mu_lateral: 0.6}
terrain:
  generator: forest
  size: [30, 30]
  resolution: 0.1
  seed: 11
  trees: 40
  tree_spacing: 2.4
  keep_clear: [[3, 15], [25, 15], [3, 3], [26, 26], [15, 3], [15, 27]]
  tree_rows:
    - {from: [9, 12.6], to: [9, 17.4], count: 3}
    - {from: [16, 13.8], to: [16, 16.2], count: 2}
    - {from: [20.5, 12.6], to: [20.5, 17.4], count: 3}
tasks:
  - {name: default, start: [3.0, 15.0, 0.0], goal: [25.0, 15.0]}
  - {name: diagonal, start: [3.0, 3.0, 0.785], goal: [20.0, 20.0]}
  - {name: south_north, start: [15.0, 3.0, 1.571], goal: [15.0, 27.0]}
