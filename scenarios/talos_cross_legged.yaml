# Cross-legged walking on Talos (models/talos): the narrow walk of `legmotion robot check`, as a
# shipped scenario. The soles (0.21 m x 0.12 m) land with their centre lines 0.08 m apart and
# 0.28 m (one sole length plus 7 cm) apart along the walk.
name: talos cross-legged walking
robot: talos
timing: {single_support: 0.8, double_support: 0.1, step_height: 0.05}
footsteps:
  - {side: right, x: 0.28, y: -0.04}
  - {side: left,  x: 0.56, y: 0.04}
  - {side: right, x: 0.84, y: -0.04}
  - {side: left,  x: 0.84, y: 0.13}      # back to the nominal stance width (0.17 m) beside the right sole
