# AgileX Scout 2.0 (published datasheet values). Lengths [m], mass [kg], speeds [m/s].
name: scout2
body_length: 0.930
body_width: 0.699
body_height: 0.348
wheelbase: 0.498
track: 0.583
wheel_radius: 0.165
wheel_width: 0.12
mass: 62.0
payload: 0.0
com_height: 0.35     # the paper's h
max_speed: 1.5
max_yaw_rate: 2.5    # [rad/s]
max_accel: 0.5       # [m/s^2] the planners' a_max (no firmware ramp is published)
ground_clearance: 0.135
max_yaw_accel: 3.0   # [rad/s^2]
# Simulator tuning (sim/): stiff suspension so the chassis barely leans before it
# tips, with droop so the wheels keep contact; a relaxing elasto-plastic tyre; plain
# differential wheel-speed mixing; motor torque and power limits. Friction is the
# ground's: a world file's `ground: {mu_longitudinal, mu_lateral}`.
sim:
  friction: 1.0
