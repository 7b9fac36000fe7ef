# Robot config of the Unitree G1 (29 DoF) from example-robot-data: the worked example of
# docs/robots.md (not a bundled robot). It shows the keys a robot without sole links needs: sole
# frames added by offset, leg joints by role (G1's hip is pitch-roll-yaw from the pelvis down),
# velocity limit overrides. Every value below is read from the URDF or assumed (marked).
name: g1
urdf: "cmeel://example-robot-data/robots/g1_description/urdf/g1_29dof_rev_1_0.urdf"
root_link: pelvis
legs:
  right:
    joints: {hip_yaw: right_hip_yaw_joint, hip_roll: right_hip_roll_joint, hip_pitch: right_hip_pitch_joint,
             knee: right_knee_joint, ankle_pitch: right_ankle_pitch_joint, ankle_roll: right_ankle_roll_joint}
    sole_frame: right_sole
    sole_offset: {parent: right_ankle_roll_link, xyz: [0.0, 0.0, -0.035], rpy: [0.0, 0.0, 0.0]}
  left:
    joints: {hip_yaw: left_hip_yaw_joint, hip_roll: left_hip_roll_joint, hip_pitch: left_hip_pitch_joint,
             knee: left_knee_joint, ankle_pitch: left_ankle_pitch_joint, ankle_roll: left_ankle_roll_joint}
    sole_frame: left_sole
    sole_offset: {parent: left_ankle_roll_link, xyz: [0.0, 0.0, -0.035], rpy: [0.0, 0.0, 0.0]}
# Arms held slightly away from the body (assumed); every other non-leg joint at 0 [rad].
locked_joints: {left_shoulder_roll_joint: 0.2, right_shoulder_roll_joint: -0.2}
# The four contact points of the URDF's ankle_roll collision (spheres of 5 mm, 0.035 m below the
# ankle-roll origin): heel at x = -0.05, width 0.05; toe at x = 0.12, width 0.06 [m].
sole_polygon:
  left: [[0.12, 0.03], [-0.05, 0.025], [-0.05, -0.025], [0.12, -0.03]]
  right: mirror
zmp_point: sole_centre
# The URDF's 20-32 rad/s are motor limits the joint dampers never come near; the walks are
# generated under an assumed cap of 10 rad/s on every leg joint (an assumption, not G1 data).
joint_limits:
  left_hip_pitch_joint: {velocity: 10.0}
  left_hip_roll_joint: {velocity: 10.0}
  left_hip_yaw_joint: {velocity: 10.0}
  left_knee_joint: {velocity: 10.0}
  left_ankle_pitch_joint: {velocity: 10.0}
  left_ankle_roll_joint: {velocity: 10.0}
  right_hip_pitch_joint: {velocity: 10.0}
  right_hip_roll_joint: {velocity: 10.0}
  right_hip_yaw_joint: {velocity: 10.0}
  right_knee_joint: {velocity: 10.0}
  right_ankle_pitch_joint: {velocity: 10.0}
  right_ankle_roll_joint: {velocity: 10.0}
half_sitting_deg:
  right_hip_yaw_joint: 0
  right_hip_roll_joint: 0
  right_hip_pitch_joint: -20
  right_knee_joint: 40
  right_ankle_pitch_joint: -20
  right_ankle_roll_joint: 0
  left_hip_yaw_joint: 0
  left_hip_roll_joint: 0
  left_hip_pitch_joint: -20
  left_knee_joint: 40
  left_ankle_pitch_joint: -20
  left_ankle_roll_joint: 0
# Three spheres per shank (knee link: origin on the knee axis, ankle 0.300 m below) and two per
# foot (ankle-roll link: origin at the ankle, sole 0.035 m below), on the foot's centre line.
collision_spheres:             # center in the link frame [m]
  - {name: r_shank_0, link: right_knee_link, center: [0.0, 0.0, -0.07], radius: 0.045}
  - {name: r_shank_1, link: right_knee_link, center: [0.0, 0.0, -0.15], radius: 0.045}
  - {name: r_shank_2, link: right_knee_link, center: [0.0, 0.0, -0.23], radius: 0.045}
  - {name: r_foot_heel, link: right_ankle_roll_link, center: [-0.01, 0.0, 0.0], radius: 0.035}
  - {name: r_foot_toe, link: right_ankle_roll_link, center: [0.08, 0.0, 0.0], radius: 0.035}
  - {name: l_shank_0, link: left_knee_link, center: [0.0, 0.0, -0.07], radius: 0.045}
  - {name: l_shank_1, link: left_knee_link, center: [0.0, 0.0, -0.15], radius: 0.045}
  - {name: l_shank_2, link: left_knee_link, center: [0.0, 0.0, -0.23], radius: 0.045}
  - {name: l_foot_heel, link: left_ankle_roll_link, center: [-0.01, 0.0, 0.0], radius: 0.035}
  - {name: l_foot_toe, link: left_ankle_roll_link, center: [0.08, 0.0, 0.0], radius: 0.035}
collision_pairs: left_vs_right   # every left sphere against every right sphere (25 pairs)
