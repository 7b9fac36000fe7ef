# Robot config of g1, proposed by `legmotion robot fit` from
# g1_29dof_rev_1_0.urdf (format: docs/robot-config.md, walk-through: docs/robots.md).
# Half-sitting: waist 0.741 m above the soles (default: legs shortened by 8% of their length, less than 12% to keep the pitch joints 25 deg from their limits),
# knees 46.3 deg, COM 0.664 m, leg-length margin 8.0%, stance sphere distance 0.120 m,
# legs' meshes 0.162 m apart.
# Spheres (coverage: inflation that holds every surface sample; volume: union / convex hull):
#   right_shank (right_knee_link, collision mesh): 4 spheres, coverage 9.0 mm, volume 1.45x
#   right_foot (right_ankle_roll_link, visual mesh): 4 spheres, coverage 9.8 mm, volume 1.07x, beyond the sole 0.0 mm, sole edges uncovered 59%
#   left_shank (left_knee_link, collision mesh): 4 spheres, coverage 9.0 mm, volume 1.44x
#   left_foot (left_ankle_roll_link, visual mesh): 4 spheres, coverage 9.7 mm, volume 1.03x, beyond the sole 0.0 mm, sole edges uncovered 61%
name: g1
urdf: "cmeel://example-robot-data/robots/g1_description/urdf/g1_29dof_rev_1_0.urdf"
root_link: pelvis
legs:
  right:
    joints: {hip_yaw: right_hip_yaw_joint, hip_roll: right_hip_roll_joint, hip_pitch: right_hip_pitch_joint, knee: right_knee_joint, ankle_pitch: right_ankle_pitch_joint, ankle_roll: right_ankle_roll_joint}
    sole_frame: right_sole
    sole_offset: {parent: right_ankle_roll_link, xyz: [0.0, 0.0, -0.0354], rpy: [0.0, 0.0, 0.0]}
  left:
    joints: {hip_yaw: left_hip_yaw_joint, hip_roll: left_hip_roll_joint, hip_pitch: left_hip_pitch_joint, knee: left_knee_joint, ankle_pitch: left_ankle_pitch_joint, ankle_roll: left_ankle_roll_joint}
    sole_frame: left_sole
    sole_offset: {parent: left_ankle_roll_link, xyz: [0.0, 0.0, -0.0354], rpy: [0.0, 0.0, 0.0]}
# every joint that is not a leg joint, held at 0 [rad]
locked_joints:
  waist_yaw_joint: 0.0
  waist_roll_joint: 0.0
  waist_pitch_joint: 0.0
  left_shoulder_pitch_joint: 0.0
  left_shoulder_roll_joint: 0.2       # hand edit: arms held 11 deg away from the thighs
  left_shoulder_yaw_joint: 0.0
  left_elbow_joint: 0.0
  left_wrist_roll_joint: 0.0
  left_wrist_pitch_joint: 0.0
  left_wrist_yaw_joint: 0.0
  right_shoulder_pitch_joint: 0.0
  right_shoulder_roll_joint: -0.2      # hand edit
  right_shoulder_yaw_joint: 0.0
  right_elbow_joint: 0.0
  right_wrist_roll_joint: 0.0
  right_wrist_pitch_joint: 0.0
  right_wrist_yaw_joint: 0.0
# each foot's own outline, counter-clockwise in its sole frame [m] (lowest flat face of its mesh)
sole_polygon:
  left: [[-0.0656, -0.0032], [-0.0567, -0.0212], [-0.0386, -0.0297], [0.0469, -0.0375], [0.1055, -0.0357], [0.134, -0.0229], [0.142, -0.0056], [0.1389, 0.016], [0.1175, 0.0328], [0.0469, 0.0376], [-0.0438, 0.0289], [-0.0568, 0.0212]]
  right: [[-0.0637, -0.0106], [-0.0438, -0.0289], [0.0469, -0.0376], [0.0892, -0.0374], [0.1175, -0.0328], [0.1389, -0.016], [0.142, 0.0056], [0.134, 0.0229], [0.1055, 0.0357], [0.0469, 0.0375], [-0.0386, 0.0297], [-0.0598, 0.0177]]
# hand edit: the URDF's 20-32 rad/s are motor limits the joint dampers never come near; the
# walks are generated under a cap of 10 rad/s on every leg joint (README.md)
joint_limits:
  right_hip_yaw_joint: {velocity: 10.0}
  right_hip_roll_joint: {velocity: 10.0}
  right_hip_pitch_joint: {velocity: 10.0}
  right_knee_joint: {velocity: 10.0}
  right_ankle_pitch_joint: {velocity: 10.0}
  right_ankle_roll_joint: {velocity: 10.0}
  left_hip_yaw_joint: {velocity: 10.0}
  left_hip_roll_joint: {velocity: 10.0}
  left_hip_pitch_joint: {velocity: 10.0}
  left_knee_joint: {velocity: 10.0}
  left_ankle_pitch_joint: {velocity: 10.0}
  left_ankle_roll_joint: {velocity: 10.0}
half_sitting_deg:
  right_hip_yaw_joint: 0.0
  right_hip_roll_joint: 0.0
  right_hip_pitch_joint: -22.1524
  right_knee_joint: 46.3065
  right_ankle_pitch_joint: -24.1542
  right_ankle_roll_joint: 0.0
  left_hip_yaw_joint: 0.0
  left_hip_roll_joint: 0.0
  left_hip_pitch_joint: -22.229
  left_knee_joint: 46.3037
  left_ankle_pitch_joint: -24.0747
  left_ankle_roll_joint: 0.0
collision_spheres:             # center in the link frame [m]
  - {name: r_shank_0, link: right_knee_link, center: [0.0104, -0.0005, -0.2678], radius: 0.0434}
  - {name: r_shank_1, link: right_knee_link, center: [0.0102, 0.0011, -0.1738], radius: 0.0517}
  - {name: r_shank_2, link: right_knee_link, center: [0.0112, 0.0, -0.0897], radius: 0.0588}
  - {name: r_shank_3, link: right_knee_link, center: [0.0115, -0.0019, -0.014], radius: 0.0545}
  - {name: r_foot_0, link: right_ankle_roll_link, center: [-0.0303, -0.0001, -0.0168], radius: 0.03}
  - {name: r_foot_1, link: right_ankle_roll_link, center: [0.0157, 0.0001, -0.0128], radius: 0.0344}
  - {name: r_foot_2, link: right_ankle_roll_link, center: [0.0627, -0.0008, -0.0208], radius: 0.0367}
  - {name: r_foot_3, link: right_ankle_roll_link, center: [0.1027, 0.0011, -0.0306], radius: 0.032}
  - {name: l_shank_0, link: left_knee_link, center: [0.0113, 0.0, -0.2675], radius: 0.0434}
  - {name: l_shank_1, link: left_knee_link, center: [0.0097, 0.0004, -0.1741], radius: 0.0509}
  - {name: l_shank_2, link: left_knee_link, center: [0.0115, 0.0004, -0.0902], radius: 0.059}
  - {name: l_shank_3, link: left_knee_link, center: [0.0121, 0.0012, -0.0129], radius: 0.0544}
  - {name: l_foot_0, link: left_ankle_roll_link, center: [0.0638, -0.0005, -0.0271], radius: 0.0348}
  - {name: l_foot_1, link: left_ankle_roll_link, center: [0.0181, 0.0, -0.0122], radius: 0.0347}
  - {name: l_foot_2, link: left_ankle_roll_link, center: [0.1032, -0.0003, -0.0305], radius: 0.0314}
  - {name: l_foot_3, link: left_ankle_roll_link, center: [-0.0302, -0.0001, -0.0167], radius: 0.0302}
collision_pairs: left_vs_right
