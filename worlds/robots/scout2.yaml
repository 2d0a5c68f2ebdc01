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
max_accel: 1.5       # [m/s^2]
ground_clearance: 0.135
max_yaw_accel: 3.0   # [rad/s^2]
# Simulator tuning (sim/): stiff suspension so the chassis barely leans before it
# tips; elasto-plastic tyre friction; gyro-trimmed skid-steer turning.
sim:
  suspension_stiffness: 2000.0    # force per wheel = k * compression * total mass
  suspension_damping: 30.0
  suspension_compression: 30.0
  suspension_rest_length: 0.12    # [m]
  max_suspension_travel: 0.06     # [m]
  friction: 1.0                   # Coulomb coefficient
  friction_stick_length: 0.005    # [m]
  friction_damping_ratio: 0.7
  drive_time_constant: 0.05       # [s]
  max_wheel_speed: 1.8            # [m/s]
  turn_slip_factor: 0.0           # 0: derived from track and wheelbase
  yaw_rate_gain: 4.0              # [1/s]
  yaw_trim_limit: 0.5             # [rad/s] anti-windup bound of the gyro trim
