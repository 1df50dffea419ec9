<?xml version="1.0"?>
<!--
  Barrett BH8 hand for dtgrasp: kinematics and collision geometry, metres and radians.

  Frames. The palm link's frame is the hand frame H (common/math/NOTATION.md): origin on
  the palm's axis, +z_H the approach direction (out of the palm face), the thumb (f3) on
  the -y_H side. Every child link's frame is its joint frame: x along the link, z the
  joint axis, and for the finger links +y the inner (grasping) side.

  Numbers. The layout is GraspIt!'s Barrett.xml (DH per joint, theta = q + offset):
    f1: base T(25, 0, -1) mm, Rot 180 deg about y; spread theta = q + 90 deg, a = 50 mm,
        alpha = -90 deg; proximal theta = q + 5 deg, a = 70 mm; distal theta = q/3 + 40 deg,
        a = 55 mm.
    f2: base T(-25, 0, -1) mm; as f1 with alpha = +90 deg.
    f3: base T(0, -50, -1) mm, Rot -90 deg about y then -90 deg about z; no spread.
  Each DH step Rz(theta) Tz(d) Tx(a) Rx(alpha) is written as the next joint's origin
  Tz(d) Tx(a) Rx(alpha) Rz(offset) with the joint rotating about its z axis, so a joint
  value of 0 here is q = 0 there. In URDF rpy (R = Rz(yaw) Ry(pitch) Rx(roll)):
    Ry(180) Rz(90)           = rpy(pi, 0, pi/2)        f1 spread origin
    Rz(90)                   = rpy(0, 0, pi/2)         f2 spread origin
    Rx(-90) Rz(5 deg)        = rpy(-pi/2, 5 deg, 0)    f1 proximal origin
    Rx(+90) Rz(5 deg)        = rpy(pi/2, -5 deg, 0)    f2 proximal origin
    Ry(-90) Rz(-90) Rz(5deg) = rpy(pi/2, -5 deg, -pi/2) f3 proximal origin
    Rz(40 deg)               = rpy(0, 0, 40 deg)       distal origins
  Limits: spread 0-180 deg, proximal 0-144 deg, distal 0-48 deg (it is driven at 1/3 of
  the proximal, see barrett.yaml). The coupling, breakaway and spread preset are in
  barrett.yaml; this file is plain kinematics.

  Collision geometry: boxes only. ODE's sphere, capsule and cylinder colliders against a
  triangle mesh report nothing once the primitive's centre has passed behind a triangle,
  boxes are tested by separating axes and see any overlap. Sizes after GraspIt!'s link
  bounding boxes: palm 89 mm across, its face at z = 12.8 mm; knuckle 24 x 24 mm;
  proximal 25 mm (closing plane) x 19 mm (along the axis), reaching 10 mm behind its joint
  and 5 mm past the distal joint; distal 19 mm thick x 23 mm wide, its tip 55 mm from the
  distal joint.
-->
<robot name="barrett_bh8">

  <link name="palm">
    <collision>
      <origin xyz="0 0 -0.03505" rpy="0 0 0"/>
      <geometry><box size="0.089 0.089 0.0957"/></geometry>
    </collision>
    <!-- the thumb's fixed knuckle housing around its proximal joint -->
    <collision>
      <origin xyz="0 -0.05 -0.001" rpy="0 0 0"/>
      <geometry><box size="0.024 0.024 0.024"/></geometry>
    </collision>
  </link>

  <!-- ============================== finger 1 ============================== -->
  <joint name="f1_spread" type="revolute">
    <parent link="palm"/>
    <child link="f1_knuckle"/>
    <origin xyz="0.025 0 -0.001" rpy="3.141592653589793 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="3.141592653589793" effort="5" velocity="1"/>
  </joint>
  <link name="f1_knuckle">
    <collision>
      <origin xyz="0.025 0 0" rpy="0 0 0"/>
      <geometry><box size="0.074 0.024 0.024"/></geometry>
    </collision>
  </link>

  <joint name="f1_proximal" type="revolute">
    <parent link="f1_knuckle"/>
    <child link="f1_proximal"/>
    <origin xyz="0.05 0 0" rpy="-1.5707963267948966 0.08726646259971647 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.5132741228718345" effort="5" velocity="1"/>
  </joint>
  <link name="f1_proximal">
    <collision>
      <origin xyz="0.0325 0.001 0" rpy="0 0 0"/>
      <geometry><box size="0.085 0.025 0.019"/></geometry>
    </collision>
  </link>

  <joint name="f1_distal" type="revolute">
    <parent link="f1_proximal"/>
    <child link="f1_distal"/>
    <origin xyz="0.07 0 0" rpy="0 0 0.6981317007977318"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.8377580409572782" effort="5" velocity="1"/>
  </joint>
  <link name="f1_distal">
    <collision>
      <origin xyz="0.0235 0.001 0" rpy="0 0 0"/>
      <geometry><box size="0.063 0.019 0.023"/></geometry>
    </collision>
  </link>

  <joint name="f1_tip" type="fixed">
    <parent link="f1_distal"/>
    <child link="f1_tip"/>
    <origin xyz="0.055 0 0" rpy="0 0 0"/>
  </joint>
  <link name="f1_tip"/>

  <!-- ============================== finger 2 ============================== -->
  <joint name="f2_spread" type="revolute">
    <parent link="palm"/>
    <child link="f2_knuckle"/>
    <origin xyz="-0.025 0 -0.001" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="3.141592653589793" effort="5" velocity="1"/>
  </joint>
  <link name="f2_knuckle">
    <collision>
      <origin xyz="0.025 0 0" rpy="0 0 0"/>
      <geometry><box size="0.074 0.024 0.024"/></geometry>
    </collision>
  </link>

  <joint name="f2_proximal" type="revolute">
    <parent link="f2_knuckle"/>
    <child link="f2_proximal"/>
    <origin xyz="0.05 0 0" rpy="1.5707963267948966 -0.08726646259971647 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.5132741228718345" effort="5" velocity="1"/>
  </joint>
  <link name="f2_proximal">
    <collision>
      <origin xyz="0.0325 0.001 0" rpy="0 0 0"/>
      <geometry><box size="0.085 0.025 0.019"/></geometry>
    </collision>
  </link>

  <joint name="f2_distal" type="revolute">
    <parent link="f2_proximal"/>
    <child link="f2_distal"/>
    <origin xyz="0.07 0 0" rpy="0 0 0.6981317007977318"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.8377580409572782" effort="5" velocity="1"/>
  </joint>
  <link name="f2_distal">
    <collision>
      <origin xyz="0.0235 0.001 0" rpy="0 0 0"/>
      <geometry><box size="0.063 0.019 0.023"/></geometry>
    </collision>
  </link>

  <joint name="f2_tip" type="fixed">
    <parent link="f2_distal"/>
    <child link="f2_tip"/>
    <origin xyz="0.055 0 0" rpy="0 0 0"/>
  </joint>
  <link name="f2_tip"/>

  <!-- ========================== finger 3, the thumb ======================== -->
  <joint name="f3_proximal" type="revolute">
    <parent link="palm"/>
    <child link="f3_proximal"/>
    <origin xyz="0 -0.05 -0.001" rpy="1.5707963267948966 -0.08726646259971647 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="2.5132741228718345" effort="5" velocity="1"/>
  </joint>
  <link name="f3_proximal">
    <collision>
      <origin xyz="0.0325 0.001 0" rpy="0 0 0"/>
      <geometry><box size="0.085 0.025 0.019"/></geometry>
    </collision>
  </link>

  <joint name="f3_distal" type="revolute">
    <parent link="f3_proximal"/>
    <child link="f3_distal"/>
    <origin xyz="0.07 0 0" rpy="0 0 0.6981317007977318"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.8377580409572782" effort="5" velocity="1"/>
  </joint>
  <link name="f3_distal">
    <collision>
      <origin xyz="0.0235 0.001 0" rpy="0 0 0"/>
      <geometry><box size="0.063 0.019 0.023"/></geometry>
    </collision>
  </link>

  <joint name="f3_tip" type="fixed">
    <parent link="f3_distal"/>
    <child link="f3_tip"/>
    <origin xyz="0.055 0 0" rpy="0 0 0"/>
  </joint>
  <link name="f3_tip"/>

</robot>
