# Straight walking on Unitree G1 (example-robot-data), with the config that `legmotion robot fit`
# proposed from its URDF and meshes (models/g1/README.md lists the hand edits): 0.15 m steps at the
# nominal stance of its half-sitting posture.
name: g1 straight walking
robot: g1
timing: {single_support: 0.8, double_support: 0.1, step_height: 0.05}
footsteps:
  - {side: right, x: 0.15, y: -0.118}
  - {side: left,  x: 0.30, y: 0.118}
  - {side: right, x: 0.45, y: -0.118}
  - {side: left,  x: 0.45, y: 0.118}
