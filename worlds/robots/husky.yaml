# Clearpath Husky A200: geometry and mass from husky.urdf (its comments give the facts
# and their sources); here what a URDF does not hold. Speeds [m/s], rates [rad/s].
#   From the URDF: track 0.555, wheelbase 0.512, wheel radius 0.1651 and width 0.1143,
#   body 0.99 x 0.669 (over the wheels) x 0.39 high, ground clearance 0.13, mass 50,
#   centre of mass 0.188 above the ground: static tip angles 55.9 deg of roll and
#   53.7 deg of pitch, past the manual's 45 deg climb grade.
# Sources: Clearpath's Husky A200 User Manual (top speed 1 m/s); the limits of
# Clearpath's own ROS velocity controller for the Husky (husky_control, control.yaml:
# 1.0 m/s, 3.0 m/s^2, 2.0 rad/s, 6.0 rad/s^2).
name: husky
urdf: husky.urdf
payload: 0.0
max_speed: 1.0
max_yaw_rate: 2.0    # [rad/s]
max_accel: 3.0       # [m/s^2]
max_yaw_accel: 6.0   # [rad/s^2]
# Simulator tuning (sim/). The Husky has no springs: a stiff suspension stands for its
# pneumatic tyres (1.6 mm static sag), so that the body leans little before it tips (it
# tips 1.1 deg of roll and 1.3 deg of pitch below atan(half span / h) in
# tests/sim/test_sim_second_robot.cpp; 1000 gave 1.5 and 1.8). Friction is the ground's
# (a world file's `ground:`).
sim:
  suspension_stiffness: 1500.0    # force per wheel = k * compression * total mass: 1.6 mm static sag
  suspension_damping: 26.0        # damping ratio 0.67
  suspension_compression: 26.0
  suspension_rest_length: 0.12    # [m]
  max_suspension_travel: 0.06     # [m] (no springs: an assumption)
  friction_stick_length: 0.003    # [m]
  friction_damping_ratio: 0.7
  tyre_relaxation_length: 0.165   # [m] ~ wheel radius
  drive_time_constant: 0.05       # [s] (not published: as the Scout's)
  max_wheel_speed: 1.0            # [m/s] the Husky's top speed
  track_factor: 1.0               # wheel speeds v -/+ omega * track / 2 (the manual's W = 0.555 m)
  # In a pivot turn it yaws at 0.54 of the command (b^2 / (a^2 + b^2)): the tracker closes the gap.
  # No torque or gearing is published: assumed. 40 N m per wheel holds the robot on its
  # two downhill wheels at its 53.7 deg pitch tip angle (50 kg: 32.7 N m each), so that
  # the geometry and the ground limit it, not the motors, and it covers the manual's 45 deg
  # climb grade with the 20 kg all-terrain payload (70 kg: 20 N m per wheel); peak power
  # 200 W per wheel.
  wheel_peak_torque: 40.0         # [N m]
  wheel_peak_power: 200.0         # [W]
