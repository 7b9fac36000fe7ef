# Straight walking on Talos (example-robot-data), to show that nothing is HRP-2-specific: the
# robot config models/talos/config.yaml names the leg joints, soles and collision spheres, and
# locks the 20 upper-body joints at their half-sitting values.
name: talos straight walking
robot: talos
timing: {single_support: 0.8, double_support: 0.1, step_height: 0.06}
footsteps:
  - {side: right, x: 0.15, y: -0.085}
  - {side: left,  x: 0.30, y: 0.085}
  - {side: right, x: 0.45, y: -0.085}
  - {side: left,  x: 0.45, y: 0.085}
