<?xml version="1.0"?>
<!--
  Planar 3-link arm: revolute joints about +y, links along local +x (a positive angle tilts
  the link down), base at z = 0.8 m. Link lengths 0.4 / 0.4 / 0.2 m, masses 3 / 2 / 1 kg,
  centres of mass at mid-link; inertias about the COM are those of uniform capsules of radii
  0.03 / 0.025 / 0.015 m (the values MuJoCo derives for the team's bench arm, arm3.xml), so
  this is the arm of the MuJoCo comparison task. The tool link "ee" is a massless sphere of
  radius 0.02 m at the tip of link 3; its frame is the sphere's centre.
-->
<robot name="planar3">
  <link name="base_link">
    <collision>
      <origin xyz="0 0 0.4" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.8"/></geometry>
    </collision>
  </link>

  <joint name="j1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0.8" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.3" upper="6.3" effort="1000" velocity="100"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.0013254545454545455" ixy="0" ixz="0" iyy="0.04921181818181819" iyz="0" izz="0.04921181818181819"/>
    </inertial>
    <!-- a capsule of radius 0.03 and cylinder length 0.4, in standard URDF -->
    <collision>
      <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.4"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.03"/></geometry>
    </collision>
  </link>

  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.3" upper="6.3" effort="1000" velocity="100"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0006153846153846154" ixy="0" ixz="0" iyy="0.03167307692307692" iyz="0" izz="0.03167307692307692"/>
    </inertial>
    <!-- a capsule of radius 0.025 and cylinder length 0.4, in standard URDF -->
    <collision>
      <origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.4"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.025"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.025"/></geometry>
    </collision>
  </link>

  <joint name="j3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.3" upper="6.3" effort="1000" velocity="100"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.00011045454545454546" ixy="0" ixz="0" iyy="0.004100984848484849" iyz="0" izz="0.004100984848484849"/>
    </inertial>
    <!-- a capsule of radius 0.015 and cylinder length 0.2, in standard URDF -->
    <collision>
      <origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.015" length="0.2"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
    </collision>
  </link>

  <joint name="ee_fixed" type="fixed">
    <parent link="link3"/>
    <child link="ee"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
  </joint>
  <link name="ee">
    <collision>
      <geometry><sphere radius="0.02"/></geometry>
    </collision>
  </link>
</robot>
