# Grasp configuration of the Franka Emika Hand (parallel jaws) for dtgrasp. SI units
# (metres, radians). Kinematics and collision boxes are in franka.urdf.
name: franka_hand
urdf: franka.urdf

palm_link: hand
# The hand approaches along +z (towards the fingers); the jaws close along y, which plays
# the Barrett thumb's role for the planner (it orients the closing direction). No spread.
approach_axis: [0, 0, 1]
thumb_axis: [0, 1, 0]

# The URDF couples the jaws (finger_joint2 mimics finger_joint1), as the real gripper's
# one motor does. Here each jaw is a closing DOF of its own, which overrides the mimic: a
# jaw stops where it touches and the other closes on until it touches too, the grasp a
# centring gripper, or the coupled one on an object that can slide between its jaws,
# ends with. A DOF value q drives its joint at ratio -1: q runs from -0.04 (open) to 0
# (closed), so closing raises q as for every hand.
fingers:
  - name: left
    joints:
      - {joint: finger_joint1, ratio: -1.0}
  - name: right
    joints:
      - {joint: finger_joint2, ratio: -1.0}

close_step: 0.001               # m of jaw travel per closing step
max_travel: 0.15                # m, longest approach from the start pose
contact_threshold: 0.0002       # m, as for the Barrett (GraspIt!'s)
contact_merge_distance: 0.003   # m

# The standoff of a candidate's start pose is measured from the tool centre point between
# the rubber tips (Franka's hand_tcp, 103.4 mm ahead of the hand frame), not from the
# frame: the fingers stand that far ahead of it.
tcp_depth: 0.1034
