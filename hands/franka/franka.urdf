<?xml version="1.0"?>
<!-- The Franka Emika Hand (Panda / FR3), a parallel-jaw gripper, as dtgrasp simulates it:
     collision boxes only (dtgrasp supports boxes, cylinders and spheres).

     Kinematics and finger boxes: Franka's own description (franka_description,
     end_effectors/common/franka_hand.xacro). Frame "hand" is the flange-side hand frame:
     z points out of the hand towards the fingers, the jaws slide along y. Both finger
     joints sit at z = 58.4 mm; finger_joint1 moves the left finger along +y,
     finger_joint2 (turned half a turn about z) the right one along -y, each 0 (closed)
     to 40 mm (open): an 80 mm stroke. The TCP between the rubber tips is at z = 103.4 mm.

     Each finger has four boxes, as Franka publishes them (in the finger's frame, m):
       screw mount     at (0, 0.0185, 0.011),    22 x 15 x 20 mm
       carriage sledge at (0, 0.0068, 0.0022),   22 x 8.8 x 3.8 mm
       diagonal finger at (0, 0.0159, 0.02835),  17.5 x 7 x 23.5 mm, turned 30 deg about x
       rubber tip      at (0, 0.00758, 0.04525), 17.5 x 15.2 x 18.5 mm
     (the right finger's diagonal box is turned -30 deg about x and half a turn about z,
     as published).

     The hand body: Franka publishes it only as a mesh and as a collision capsule (radius
     40 mm, 100 mm long along y, its axis at z = 40 mm: 80 x 180 mm across). Here it is
     that capsule's outline, 80 mm (x) by 180 mm (y), as a box from the flange (z = 0) up
     to the plane the fingers slide on (z = 58.4 mm): the capsule itself reaches 21.6 mm
     above that plane, into the gap between the jaws, where the real housing does not. -->
<robot name="franka_hand">
  <link name="hand">
    <collision>
      <origin xyz="0 0 0.0292" rpy="0 0 0"/>
      <geometry><box size="0.08 0.18 0.0584"/></geometry>
    </collision>
  </link>
  <link name="leftfinger">
    <collision>
      <origin xyz="0 0.0185 0.011" rpy="0 0 0"/>
      <geometry><box size="0.022 0.015 0.020"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.0068 0.0022" rpy="0 0 0"/>
      <geometry><box size="0.022 0.0088 0.0038"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.0159 0.02835" rpy="0.5235987755982988 0 0"/>
      <geometry><box size="0.0175 0.007 0.0235"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.00758 0.04525" rpy="0 0 0"/>
      <geometry><box size="0.0175 0.0152 0.0185"/></geometry>
    </collision>
  </link>
  <link name="rightfinger">
    <collision>
      <origin xyz="0 0.0185 0.011" rpy="0 0 0"/>
      <geometry><box size="0.022 0.015 0.020"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.0068 0.0022" rpy="0 0 0"/>
      <geometry><box size="0.022 0.0088 0.0038"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.0159 0.02835" rpy="-0.5235987755982988 0 3.141592653589793"/>
      <geometry><box size="0.0175 0.007 0.0235"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.00758 0.04525" rpy="0 0 0"/>
      <geometry><box size="0.0175 0.0152 0.0185"/></geometry>
    </collision>
  </link>
  <joint name="finger_joint1" type="prismatic">
    <parent link="hand"/>
    <child link="leftfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="100" lower="0.0" upper="0.04" velocity="0.2"/>
  </joint>
  <joint name="finger_joint2" type="prismatic">
    <parent link="hand"/>
    <child link="rightfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 3.141592653589793"/>
    <axis xyz="0 1 0"/>
    <limit effort="100" lower="0.0" upper="0.04" velocity="0.2"/>
    <mimic joint="finger_joint1"/>
  </joint>
</robot>
