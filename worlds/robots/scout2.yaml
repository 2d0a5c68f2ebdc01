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
  suspension_stiffness: 500.0     # force per wheel = k * compression * total mass: 4.9 mm static sag
  suspension_damping: 15.0        # damping ratio 0.67
  suspension_compression: 15.0
  suspension_rest_length: 0.12    # [m]
  max_suspension_travel: 0.06     # [m] compression and droop (not published: assumed)
  friction_stick_length: 0.005    # [m]
  friction_damping_ratio: 0.7
  tyre_relaxation_length: 0.165   # [m] ~ wheel radius (Pacejka's rule of thumb)
  drive_time_constant: 0.05       # [s]
  max_wheel_speed: 1.5            # [m/s] the Scout's top speed
  track_factor: 1.0               # wheel speeds v -/+ omega * track / 2
  wheel_peak_torque: 51.5         # [N m] 3x the rated 17.2 (200 W, 1:30; assumed 3000 rpm, 90 %)
  wheel_peak_power: 400.0         # [W] 2x rated
