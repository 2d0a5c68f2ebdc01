# The rough-terrain suite: 100 generated worlds of six families, 5 tasks each (12-25 m
# straight-line), every task proved drivable by the route check and labelled with its
# difficulty; half the worlds are test worlds by their seed (tuning may use only the
# train worlds: train.yaml).
#
#   capbench suite generate suites/rough.yaml --out build/suites/rough
#   capbench run build/suites/rough/experiment.yaml --out build/runs/rough --jobs 2
#
# Ranges are drawn uniformly per world (reals in steps of 1e-3, integers inclusive);
# the other keys of each terrain are fixed. The families and the keys that set their
# difficulty are described in worlds/src/generators.cpp and the README ("Suites").
name: rough
description: six families of rough terrain, tasks proved drivable, train/test by seed
seed: 2026
tasks_per_world: 5
task_length_m: [12, 25]
test_fraction: 0.5
size: [40, 40]
resolution: 0.1
robot: ../worlds/robots/scout2.yaml
ground: {mu_longitudinal: 0.6, mu_lateral: 0.6}
# Every sample under a 0.6 m footprint below 20 deg (well under the Scout's static tip
# angles of about 35 deg in pitch and 40 deg in roll), 0.3 m clear of obstacles.
route_check: {max_slope_deg: 20, footprint_radius_m: 0.6, clearance_m: 0.3, cell_m: 0.2}
families:
  # Rolling hills with one steep-faced hill (like worlds/hilliness.yaml).
  - name: hills
    worlds: 17
    terrain: {generator: hilliness}
    ranges:
      hill_x: [10, 30]
      hill_y: [10, 30]
      hill_height: [2, 4]
      steep_span: [2, 4]
      ramp_azimuth_deg: [-180, 180]
      rolling_height: [0.4, 1.2]
    int_ranges: {rolling_hills: [4, 10], bumps: [30, 90], potholes: [20, 50]}
  # Trees on undulating ground with steep mounds (like worlds/forest.yaml).
  - name: forest
    worlds: 17
    terrain: {generator: forest}
    ranges: {undulation: [0.4, 1.2], wavelength: [6, 12], mound_height: [0.4, 1.2], tree_spacing: [2.0, 3.0]}
    int_ranges: {trees: [30, 90], mounds: [2, 6]}
  # Craters (bowl walls up to atan(2 depth / radius)) and potholes.
  - name: craters
    worlds: 17
    terrain: {generator: craters, crater_radius: [1.5, 3.0]}
    ranges: {crater_depth: [0.4, 1.2], rim_height: [0.1, 0.35], undulation: [0.1, 0.5]}
    int_ranges: {craters: [4, 12], potholes: [20, 60]}
  # Ridges across x with narrow passes, ravines between them.
  - name: ridges
    worlds: 17
    terrain: {generator: ridges}
    ranges:
      ridge_height: [0.6, 1.6]
      ridge_half_width: [1.5, 2.5]
      ridge_spacing: [6, 9]
      pass_width: [1.4, 2.4]
      ravine_depth: [0.2, 0.6]
    int_ranges: {passes: [1, 3]}
  # Terraces and steps: faces from about 8 deg (gentle, drivable) to beyond 50 deg.
  - name: terraces
    worlds: 16
    terrain: {generator: terraces}
    ranges:
      terrace_width: [3, 5]
      step_height: [0.15, 0.45]
      step_run: [0.6, 2.0]
      jitter: [0, 0.3]
      undulation: [0.1, 0.4]
  # A mixture: craters and potholes under a forest (the sum of their heights, the
  # forest's trees).
  - name: crater_forest
    worlds: 16
    terrain:
      generator: mixture
      components:
        - {generator: craters, crater_radius: [1.5, 3.0], undulation: 0.3}
        - {generator: forest, undulation: 0.0, mound_height: 0.0}
    ranges: {"components[0].crater_depth": [0.4, 1.0]}
    int_ranges: {"components[0].craters": [4, 10], "components[1].trees": [30, 70]}
# The suite's default experiment: the four local planners with the target only, one
# repetition, on every world (100 x 5 x 4 = 2,000 episodes).
experiment:
  split: all
  seed: 2026
  repetitions: 1
  variation: {map_noise_m: 0.01, imu_noise_rad: 0.002}
  settings: {episode.timeout_s: 75}
  global_sources:
    - {source: none}
  planners:
    - {planner: cap, set: {cap.v_max: 0.8, cap.a_max: 0.5}}
    - {planner: teb, set: {teb.v_max: 0.8, teb.a_max: 0.5}}
    - {planner: uneven, set: {uneven.v_max: 0.8, uneven.a_max: 0.5}}
    - {planner: putn, set: {putn.v_max: 0.8, putn.a_max: 0.5}}
