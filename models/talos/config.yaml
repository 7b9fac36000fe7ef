# Robot config of Talos from example-robot-data (choices explained in README.md).
name: talos
urdf: "cmeel://example-robot-data/robots/talos_data/robots/talos_reduced.urdf"
root_link: base_link
legs:
  right: {joints: [leg_right_1_joint, leg_right_2_joint, leg_right_3_joint, leg_right_4_joint, leg_right_5_joint, leg_right_6_joint], sole_frame: right_sole_link}
  left:  {joints: [leg_left_1_joint, leg_left_2_joint, leg_left_3_joint, leg_left_4_joint, leg_left_5_joint, leg_left_6_joint], sole_frame: left_sole_link}
# Every non-leg joint at its half_sitting value of talos_data/srdf/talos.srdf [rad]; the
# grippers are not in that group state and are held at 0.
locked_joints:
  torso_1_joint: 0.0
  torso_2_joint: 0.006761
  head_1_joint: 0.0
  head_2_joint: 0.0
  arm_left_1_joint: 0.25847
  arm_left_2_joint: 0.173046
  arm_left_3_joint: -0.0002
  arm_left_4_joint: -0.525366
  arm_left_5_joint: 0.0
  arm_left_6_joint: 0.0
  arm_left_7_joint: 0.1
  arm_right_1_joint: -0.25847
  arm_right_2_joint: -0.173046
  arm_right_3_joint: 0.0002
  arm_right_4_joint: -0.525366
  arm_right_5_joint: 0.0
  arm_right_6_joint: 0.0
  arm_right_7_joint: 0.1
  gripper_left_joint: 0.0
  gripper_right_joint: 0.0
# Sole outline in the sole frame, counter-clockwise [m], measured from the ankle_X collision
# mesh below 0.1 m under the ankle (x -0.1125..0.1006, y -0.0651..0.0647), rounded inward.
sole_polygon: [[0.10, 0.065], [-0.11, 0.065], [-0.11, -0.065], [0.10, -0.065]]
# Legs of the SRDF half_sitting state, in degrees.
half_sitting_deg:
  leg_right_1_joint: 0.0
  leg_right_2_joint: 0.0
  leg_right_3_joint: -23.568848085824467
  leg_right_4_joint: 49.239706434645385
  leg_right_5_joint: -25.670858348820918
  leg_right_6_joint: -0.09786119140834461
  leg_left_1_joint: 0.0
  leg_left_2_joint: 0.0
  leg_left_3_joint: -23.568848085824467
  leg_left_4_joint: 49.239706434645385
  leg_left_5_joint: -25.670858348820918
  leg_left_6_joint: -0.09786119140834461
# Three spheres per shank (leg_*_4_link: origin on the knee axis, ankle 0.325 m below) and two
# per foot (leg_*_6_link: origin at the ankle, sole 0.107 m below), radius 0.06 m.
collision_spheres:             # center in the link frame [m]
  - {name: r_shank_0, link: leg_right_4_link, center: [0.0, 0.0, -0.08], radius: 0.06}
  - {name: r_shank_1, link: leg_right_4_link, center: [0.0, 0.0, -0.17], radius: 0.06}
  - {name: r_shank_2, link: leg_right_4_link, center: [0.0, 0.0, -0.26], radius: 0.06}
  - {name: r_foot_heel, link: leg_right_6_link, center: [-0.055, 0.0, -0.052], radius: 0.06}
  - {name: r_foot_toe, link: leg_right_6_link, center: [0.045, 0.0, -0.052], radius: 0.06}
  - {name: l_shank_0, link: leg_left_4_link, center: [0.0, 0.0, -0.08], radius: 0.06}
  - {name: l_shank_1, link: leg_left_4_link, center: [0.0, 0.0, -0.17], radius: 0.06}
  - {name: l_shank_2, link: leg_left_4_link, center: [0.0, 0.0, -0.26], radius: 0.06}
  - {name: l_foot_heel, link: leg_left_6_link, center: [-0.055, 0.0, -0.052], radius: 0.06}
  - {name: l_foot_toe, link: leg_left_6_link, center: [0.045, 0.0, -0.052], radius: 0.06}
collision_pairs: left_vs_right   # every left sphere against every right sphere (25 pairs)
