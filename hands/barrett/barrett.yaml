# Grasp configuration of the Barrett BH8 hand for dtgrasp (read by hand::LoadHand).
# SI units (metres, radians) unless the name says otherwise (..._deg). Paths are relative
# to this file. The kinematics and collision geometry are in the URDF; this file says how
# the hand grasps: which joints move together, which break away, how it approaches.
name: barrett_bh8
urdf: barrett.urdf

# The hand frame H is this link's frame.
palm_link: palm
# In H, unit vectors: the hand moves along approach_axis towards the object; the thumb
# points along thumb_axis (the planner orients it; the thumb is f3, at y < 0).
approach_axis: [0, 0, 1]
thumb_axis: [0, -1, 0]

# The spread DOF: held fixed while closing. Both joints rotate at ratio 1; their axes in
# the URDF point in opposite senses, so f1 and f2 turn opposite ways (0 = side by side,
# opposite the thumb; 180 deg = all three on one side).
spread:
  name: spread
  joints:
    - {joint: f1_spread, ratio: 1.0}
    - {joint: f2_spread, ratio: 1.0}
  preset_deg: 60          # GraspIt!'s PR_circle tripod: the three fingers 120 deg apart

# Closing DOFs, one per finger, joints from the palm outwards. joint value = ratio * q.
# breakaway: when the link this joint moves touches, the joint stops but the joints
# after it keep closing (Barrett's TorqueSwitch, GraspIt!'s BreakAwayDOF). A touch on a
# link moved by a joint without breakaway stops the whole finger.
fingers:
  - name: f1
    joints:
      - {joint: f1_proximal, ratio: 1.0, breakaway: true}
      - {joint: f1_distal, ratio: 0.3333333333333333}
  - name: f2
    joints:
      - {joint: f2_proximal, ratio: 1.0, breakaway: true}
      - {joint: f2_distal, ratio: 0.3333333333333333}
  - name: f3
    joints:
      - {joint: f3_proximal, ratio: 1.0, breakaway: true}
      - {joint: f3_distal, ratio: 0.3333333333333333}

# The planner's candidates approach along the inward normal turned halfway toward the
# object's centroid (0: along the normal, the paper's; 1: at the centroid). A wrapping hand
# closes around the centre of mass this way; planner_bench (15 objects) measured 0.5 best.
approach_aim: 0.5

close_step: 0.01                # rad of finger DOF per closing step (GraspIt!'s autoGrasp)
max_travel: 0.15                # m, longest approach from the start pose
contact_threshold: 0.0002       # m, a link this close to the object is in contact (GraspIt!)
contact_merge_distance: 0.003   # m, contacts of one link closer than this are one (GraspIt!)

# Link pairs never tested against each other (parent-child pairs never are): parts that
# overlap by construction. Every other pair of links stops a closing finger on contact.
disabled_collisions:
  - [palm, f1_proximal]
  - [palm, f2_proximal]
  - [palm, f3_proximal]
