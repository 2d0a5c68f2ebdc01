<?xml version="1.0"?>
<!--
  Clearpath Husky A200: a minimal URDF written for capbench from published figures (none
  of Clearpath's description files is copied). capbench reads from it the wheel
  rectangle, the wheel radius and width, the body box, the mass, the centre of mass and
  the inertia tensor (every link's, the wheels included); husky.yaml beside it gives the
  rest. Lengths [m], masses [kg], inertias [kg m^2].

  Facts and sources:
  - Clearpath, Husky A200 User Manual, "System Specifications" and "Robot Equations"
    (docs.clearpathrobotics.com/docs_robots/outdoor_robots/husky/a200/user_manual_husky):
    990 x 670 x 390 mm (length, width, height), wheelbase 512 mm, ground clearance
    130 mm, mass 50 kg, top speed 1 m/s, climb grade 45 deg, traversal grade 30 deg;
    effective track W = 0.555 m (the specification table rounds the track to 550 mm).
  - Clearpath's ROS description of the A200 (clearpath_platform_description, and
    husky_description in github.com/husky/husky): wheel radius 0.1651 m (13 in tyres),
    wheel width 0.1143 m, wheel mass 2.637 kg, wheel axles 0.03282 m above the bottom
    plate, chassis box 0.9874 x 0.5709 m in plan, chassis centre of mass 0.062 m above
    the bottom plate, i.e. 0.194 m above the ground.
  Choices made here: the chassis is one box over the full length and the description's
  width, from the ground clearance to the overall height (0.13 to 0.39 m above the
  ground); the chassis carries the 50 kg less the four wheels (39.452 kg) at that centre
  of mass height, centred in plan (the description's small lateral offset is dropped:
  the simulator puts the centre of mass over the middle of the wheels); inertias are a
  solid box's and solid cylinders'. The whole robot's centre of mass is then
  (39.452 * 0.194 + 4 * 2.637 * 0.1651) / 50 = 0.1879 m above the ground.

  base_link: the middle of the chassis's underside, at the manual's 0.130 m ground
  clearance (Clearpath's bottom plate sits at 0.1651 - 0.03282 = 0.1323 m); x forward,
  y left, z up. Wheel centres 0.1651 m above the ground: z = 0.0351.
-->
<robot name="husky">
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.064" rpy="0 0 0"/>
      <mass value="39.452"/>
      <inertia ixx="1.29416" ixy="0" ixz="0" iyy="3.44449" iyz="0" izz="4.29416"/>
    </inertial>
    <collision name="chassis">
      <origin xyz="0 0 0.130" rpy="0 0 0"/>
      <geometry>
        <box size="0.990 0.571 0.260"/>
      </geometry>
    </collision>
  </link>

  <!-- Footprint on the ground (REP 105), for tools that expect one. -->
  <link name="base_footprint"/>
  <joint name="base_footprint_joint" type="fixed">
    <origin xyz="0 0 -0.130" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="base_footprint"/>
  </joint>

  <link name="front_left_wheel_link">
    <inertial>
      <mass value="2.637"/>
      <inertia ixx="0.020841" ixy="0" ixz="0" iyy="0.035940" iyz="0" izz="0.020841"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.1651" length="0.1143"/>
      </geometry>
    </collision>
  </link>
  <joint name="front_left_wheel" type="continuous">
    <origin xyz="0.256 0.2775 0.0351" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="front_left_wheel_link"/>
    <axis xyz="0 1 0"/>
  </joint>

  <link name="front_right_wheel_link">
    <inertial>
      <mass value="2.637"/>
      <inertia ixx="0.020841" ixy="0" ixz="0" iyy="0.035940" iyz="0" izz="0.020841"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.1651" length="0.1143"/>
      </geometry>
    </collision>
  </link>
  <joint name="front_right_wheel" type="continuous">
    <origin xyz="0.256 -0.2775 0.0351" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="front_right_wheel_link"/>
    <axis xyz="0 1 0"/>
  </joint>

  <link name="rear_left_wheel_link">
    <inertial>
      <mass value="2.637"/>
      <inertia ixx="0.020841" ixy="0" ixz="0" iyy="0.035940" iyz="0" izz="0.020841"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.1651" length="0.1143"/>
      </geometry>
    </collision>
  </link>
  <joint name="rear_left_wheel" type="continuous">
    <origin xyz="-0.256 0.2775 0.0351" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="rear_left_wheel_link"/>
    <axis xyz="0 1 0"/>
  </joint>

  <link name="rear_right_wheel_link">
    <inertial>
      <mass value="2.637"/>
      <inertia ixx="0.020841" ixy="0" ixz="0" iyy="0.035940" iyz="0" izz="0.020841"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry>
        <cylinder radius="0.1651" length="0.1143"/>
      </geometry>
    </collision>
  </link>
  <joint name="rear_right_wheel" type="continuous">
    <origin xyz="-0.256 -0.2775 0.0351" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="rear_right_wheel_link"/>
    <axis xyz="0 1 0"/>
  </joint>
</robot>
