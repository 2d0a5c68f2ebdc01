# The paper's "hilliness" scene: a flat-topped hill (the default goal) whose face
# towards the start is steeper than 40 deg, reachable by a ramp under 20 deg that
# winds up from the south; flanks of 25-40 deg in between, where safety depends on
# the heading (the Scout tips at about 35 deg of pitch but 40 deg of roll).
# Rolling hills, bumps, potholes and fine roughness come from the seed.
name: hilliness
description: rolling hills with a steep-faced hill whose top is the goal
robot: robots/scout2.yaml
# Tyre-ground friction, rubber on soil: 0.5-0.65 (docs/scout2-facts.md, section 3).
ground: {mu_longitudinal: 0.6, mu_lateral: 0.6}
terrain:
  generator: hilliness
  size: [40, 40]
  resolution: 0.1
  seed: 7
tasks:
  - {name: default, start: [4.0, 20.0, 0.0], goal: [24.0, 20.0]}
  - {name: from_south_east, start: [36.0, 6.0, 2.36], goal: [24.0, 20.0]}
  - {name: valley, start: [4.0, 6.0, 0.0], goal: [20.0, 3.5]}
  - {name: north_run, start: [6.0, 34.0, 0.0], goal: [28.0, 36.0]}
