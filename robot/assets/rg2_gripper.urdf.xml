<!-- A two-finger parallel gripper modelled on the OnRobot RG2: 0-110 mm stroke, 40 N grip force.
     Written into the UR5 URDF by robot/arm.py, attached to `tool0` (z along the flange axis).
     Simple boxes for collision, so contacts are cheap and the pads are flat (a friction grasp).
     Each finger is a prismatic joint whose value is half the opening (0 .. 0.055 m);
     the two are driven together in software. The TCP sits between the pads, 15 mm above the tips. -->
<robot name="rg2_fragment">
  <joint name="rg2_mount_joint" type="fixed">
    <parent link="tool0"/>
    <child link="rg2_base"/>
    <origin rpy="0 0 0" xyz="0 0 0"/>
  </joint>
  <link name="rg2_base">
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0.035"/>
      <geometry><box size="0.05 0.13 0.07"/></geometry>
      <material name="rg2_grey"><color rgba="0.55 0.57 0.6 1"/></material>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 0 0.035"/>
      <geometry><box size="0.05 0.13 0.07"/></geometry>
    </collision>
    <inertial>
      <mass value="0.5"/>
      <origin rpy="0 0 0" xyz="0 0 0.035"/>
      <inertia ixx="0.0009" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0008"/>
    </inertial>
  </link>
  <joint name="rg2_finger_left_joint" type="prismatic">
    <parent link="rg2_base"/>
    <child link="rg2_finger_left"/>
    <origin rpy="0 0 0" xyz="0 0 0.07"/>
    <axis xyz="0 1 0"/>
    <limit effort="40" lower="0" upper="0.055" velocity="0.15"/>
  </joint>
  <link name="rg2_finger_left">
    <visual>
      <origin rpy="0 0 0" xyz="0 0.006 0.04"/>
      <geometry><box size="0.022 0.012 0.08"/></geometry>
      <material name="rg2_dark"><color rgba="0.15 0.15 0.17 1"/></material>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 0.006 0.04"/>
      <geometry><box size="0.022 0.012 0.08"/></geometry>
    </collision>
    <inertial>
      <mass value="0.05"/>
      <origin rpy="0 0 0" xyz="0 0.006 0.04"/>
      <inertia ixx="0.00003" ixy="0" ixz="0" iyy="0.00003" iyz="0" izz="0.000003"/>
    </inertial>
  </link>
  <joint name="rg2_finger_right_joint" type="prismatic">
    <parent link="rg2_base"/>
    <child link="rg2_finger_right"/>
    <origin rpy="0 0 0" xyz="0 0 0.07"/>
    <axis xyz="0 -1 0"/>
    <limit effort="40" lower="0" upper="0.055" velocity="0.15"/>
  </joint>
  <link name="rg2_finger_right">
    <visual>
      <origin rpy="0 0 0" xyz="0 -0.006 0.04"/>
      <geometry><box size="0.022 0.012 0.08"/></geometry>
      <material name="rg2_dark"><color rgba="0.15 0.15 0.17 1"/></material>
    </visual>
    <collision>
      <origin rpy="0 0 0" xyz="0 -0.006 0.04"/>
      <geometry><box size="0.022 0.012 0.08"/></geometry>
    </collision>
    <inertial>
      <mass value="0.05"/>
      <origin rpy="0 0 0" xyz="0 -0.006 0.04"/>
      <inertia ixx="0.00003" ixy="0" ixz="0" iyy="0.00003" iyz="0" izz="0.000003"/>
    </inertial>
  </link>
  <joint name="rg2_tcp_joint" type="fixed">
    <parent link="rg2_base"/>
    <child link="rg2_tcp"/>
    <origin rpy="0 0 0" xyz="0 0 0.135"/>
  </joint>
  <link name="rg2_tcp">
    <inertial>
      <mass value="0.001"/>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <inertia ixx="1e-7" ixy="0" ixz="0" iyy="1e-7" iyz="0" izz="1e-7"/>
    </inertial>
  </link>
</robot>
