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

  Collision geometry: boxes only, several per link. ODE's sphere, capsule and cylinder
  colliders against a triangle mesh report nothing once the primitive's centre has passed
  behind a triangle; boxes are tested by separating axes and see any overlap. The boxes
  follow GraspIt!'s Barrett link meshes (models/robots/Barrett/iv: measured, each mesh
  vertex inside the boxes of its link), converted from GraspIt!'s link frames (at the far
  end of each DH step) to these joint frames (p_here = Tx(a) Rx(alpha) p_GraspIt!):
    palm: the flat face at z = 0 (the finger bases 1 mm below it), a plate 88.6 mm across
      and 53 mm deep (y in +-26.5 mm; its corners cut in two steps), on a spine 24.8 mm wide
      and an 89 mm base from z = -34.5 to -82.9 mm; the thumb's base housing
      (x in +-12.4 mm, y in -64.4 ... -34.1 mm) is the only part above the face, up to
      z = 12.8 mm at y = -46.5 mm. Its top is a convex profile (y, z) = (-34.1, 0),
      (-40.1, 9.2), (-46.5, 12.8), (-57.3, 11.4), (-62.7, 5.8), (-64.1, 0) mm, one box
      16 mm deep under each of its five edges (a box's outer face on the edge, turned
      about x), the body below the face one more box.
    knuckles (f1, f2): under the plate from the spread axis to the proximal joint; the hub
      about the proximal joint rises to 12.8 mm above the face with the same profile as
      the thumb's housing (GraspIt!'s palm carries the thumb's knuckle in that shape), and
      the same five boxes under its edges.
    proximal links: 18.9 mm wide (along the joint axis), 26 mm thick at the base tapering
      to 22 mm, the inner (grasping, +y) face 15.0 ... 13.0 mm off the joint line; the
      rounded ends about the joints lie within the knuckle's hub and the distal link's fork.
    distal links: 23 mm wide, the pad flat at y = 10.7 mm, the back tapering from 18.9 mm
      to 15.9 mm thick, the tip 2 mm past the DH end point (55 mm from the joint).
  The boxes cover each mesh but for the face plate's rounded outline, cut in two steps
  (|y| <= 15 mm: x within 44.3 mm; |y| <= 26.5 mm: 39.7 mm), which leaves up to 2 mm of
  its rim outside between |y| = 15 and 20 mm and fills up to 9 mm past its corners beyond
  |y| = 20 mm. Other gaps: the spine's slope between f1 and f2 and the fingertip's chamfers.
-->
<robot name="barrett_bh8">

  <link name="palm">
    <!-- the face plate at its widest, down to the base (the slot under the plate, where the knuckles turn, is filled) -->
    <collision>
      <origin xyz="-0.000003 0 -0.01725" rpy="0 0 0"/>
      <geometry><box size="0.088616 0.03 0.0345"/></geometry>
    </collision>
    <!-- the face plate towards the knuckles and the thumb -->
    <collision>
      <origin xyz="0 0 -0.01725" rpy="0 0 0"/>
      <geometry><box size="0.0794 0.053 0.0345"/></geometry>
    </collision>
    <!-- the thumb's base housing below the face -->
    <collision>
      <origin xyz="0 -0.0492505 -0.01725" rpy="0 0 0"/>
      <geometry><box size="0.0248 0.030385 0.0345"/></geometry>
    </collision>
    <!-- the housing's top above the face, one box under each edge of its profile -->
    <collision>
      <origin xyz="0 -0.043752 0.000184" rpy="1.570796 -0.989027 -1.570796"/>
      <geometry><box size="0.010964 0.016 0.0248"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.047228 0.004006" rpy="1.570796 -0.513274 -1.570796"/>
      <geometry><box size="0.007393 0.016 0.0248"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.05094 0.004177" rpy="1.570796 0.124127 -1.570796"/>
      <geometry><box size="0.010904 0.016 0.0248"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.054191 0.00312" rpy="1.570796 0.814481 -1.570796"/>
      <geometry><box size="0.007781 0.016 0.0248"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 -0.055635 0.00096" rpy="1.570796 1.327147 -1.570796"/>
      <geometry><box size="0.005956 0.016 0.0248"/></geometry>
    </collision>
    <!-- the spine between the housing, the plate and the bridge between f1 and f2 -->
    <collision>
      <origin xyz="0 0.000471 -0.01725" rpy="0 0 0"/>
      <geometry><box size="0.024844 0.069058 0.0345"/></geometry>
    </collision>
    <!-- the base -->
    <collision>
      <origin xyz="0 0 -0.0587" rpy="0 0 0"/>
      <geometry><box size="0.089 0.089 0.0484"/></geometry>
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
    <!-- from the spread axis to the proximal joint, under the palm plate -->
    <collision>
      <origin xyz="0.026279 0 0.02115" rpy="0 0 0"/>
      <geometry><box size="0.076328 0.0248 0.0247"/></geometry>
    </collision>
    <!-- the hub about the proximal joint, up to the palm face -->
    <collision>
      <origin xyz="0.046027 0 0.01625" rpy="0 0 0"/>
      <geometry><box size="0.036831 0.0248 0.0345"/></geometry>
    </collision>
    <!-- the hub's top above the palm face, one box under each edge of its profile -->
    <collision>
      <origin xyz="0.043752 0 -0.001184" rpy="-1.570796 0.989027 0"/>
      <geometry><box size="0.010964 0.016 0.0248"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.047228 0 -0.005006" rpy="-1.570796 0.513274 0"/>
      <geometry><box size="0.007393 0.016 0.0248"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.05094 0 -0.005177" rpy="-1.570796 -0.124127 0"/>
      <geometry><box size="0.010904 0.016 0.0248"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.054191 0 -0.00412" rpy="-1.570796 -0.814481 0"/>
      <geometry><box size="0.007781 0.016 0.0248"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.055635 0 -0.00196" rpy="-1.570796 -1.327147 0"/>
      <geometry><box size="0.005956 0.016 0.0248"/></geometry>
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
    <!-- inner half (the rounded ends about both joints lie within the knuckle's hub and the distal link's fork) -->
    <collision>
      <origin xyz="0.025125 0.00199 -0.00009" rpy="0 0 0"/>
      <geometry><box size="0.021749 0.026 0.01888"/></geometry>
    </collision>
    <!-- outer half: the link tapers from 26 to 22 mm -->
    <collision>
      <origin xyz="0.046876 0.00199 -0.00009" rpy="0 0 0"/>
      <geometry><box size="0.021751 0.024 0.01888"/></geometry>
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
    <!-- the fork about the distal joint and the inner half -->
    <collision>
      <origin xyz="0.011249 0.000808 -0.00001" rpy="0 0 0"/>
      <geometry><box size="0.043501 0.019854 0.023"/></geometry>
    </collision>
    <!-- the outer half to the tip; the pad is flat at y = 10.7 mm, the back tapers -->
    <collision>
      <origin xyz="0.045001 0.002763 -0.00001" rpy="0 0 0"/>
      <geometry><box size="0.024001 0.015943 0.023"/></geometry>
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
    <!-- from the spread axis to the proximal joint, under the palm plate -->
    <collision>
      <origin xyz="0.026279 0 -0.02115" rpy="0 0 0"/>
      <geometry><box size="0.076328 0.0248 0.0247"/></geometry>
    </collision>
    <!-- the hub about the proximal joint, up to the palm face -->
    <collision>
      <origin xyz="0.046027 0 -0.01625" rpy="0 0 0"/>
      <geometry><box size="0.036831 0.0248 0.0345"/></geometry>
    </collision>
    <!-- the hub's top above the palm face, one box under each edge of its profile -->
    <collision>
      <origin xyz="0.043752 0 0.001184" rpy="1.570796 -0.989027 0"/>
      <geometry><box size="0.010964 0.016 0.0248"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.047228 0 0.005006" rpy="1.570796 -0.513274 0"/>
      <geometry><box size="0.007393 0.016 0.0248"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.05094 0 0.005177" rpy="1.570796 0.124127 0"/>
      <geometry><box size="0.010904 0.016 0.0248"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.054191 0 0.00412" rpy="1.570796 0.814481 0"/>
      <geometry><box size="0.007781 0.016 0.0248"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.055635 0 0.00196" rpy="1.570796 1.327147 0"/>
      <geometry><box size="0.005956 0.016 0.0248"/></geometry>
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
    <!-- inner half (the rounded ends about both joints lie within the knuckle's hub and the distal link's fork) -->
    <collision>
      <origin xyz="0.025125 0.00199 -0.00009" rpy="0 0 0"/>
      <geometry><box size="0.021749 0.026 0.01888"/></geometry>
    </collision>
    <!-- outer half: the link tapers from 26 to 22 mm -->
    <collision>
      <origin xyz="0.046876 0.00199 -0.00009" rpy="0 0 0"/>
      <geometry><box size="0.021751 0.024 0.01888"/></geometry>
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
    <!-- the fork about the distal joint and the inner half -->
    <collision>
      <origin xyz="0.011249 0.000808 -0.00001" rpy="0 0 0"/>
      <geometry><box size="0.043501 0.019854 0.023"/></geometry>
    </collision>
    <!-- the outer half to the tip; the pad is flat at y = 10.7 mm, the back tapers -->
    <collision>
      <origin xyz="0.045001 0.002763 -0.00001" rpy="0 0 0"/>
      <geometry><box size="0.024001 0.015943 0.023"/></geometry>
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
    <!-- inner half (the rounded ends about both joints lie within the knuckle's hub and the distal link's fork) -->
    <collision>
      <origin xyz="0.025125 0.00199 -0.00009" rpy="0 0 0"/>
      <geometry><box size="0.021749 0.026 0.01888"/></geometry>
    </collision>
    <!-- outer half: the link tapers from 26 to 22 mm -->
    <collision>
      <origin xyz="0.046876 0.00199 -0.00009" rpy="0 0 0"/>
      <geometry><box size="0.021751 0.024 0.01888"/></geometry>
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
    <!-- the fork about the distal joint and the inner half -->
    <collision>
      <origin xyz="0.011249 0.000808 -0.00001" rpy="0 0 0"/>
      <geometry><box size="0.043501 0.019854 0.023"/></geometry>
    </collision>
    <!-- the outer half to the tip; the pad is flat at y = 10.7 mm, the back tapers -->
    <collision>
      <origin xyz="0.045001 0.002763 -0.00001" rpy="0 0 0"/>
      <geometry><box size="0.024001 0.015943 0.023"/></geometry>
    </collision>
  </link>

  <joint name="f3_tip" type="fixed">
    <parent link="f3_distal"/>
    <child link="f3_tip"/>
    <origin xyz="0.055 0 0" rpy="0 0 0"/>
  </joint>
  <link name="f3_tip"/>

</robot>
