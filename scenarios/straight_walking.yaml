# Straight walking: six plain 0.2 m steps on the nominal stance width, the baseline of every
# other experiment (no footprint needs modifying, no pair of spheres comes near d_s).
name: straight walking
robot: hrp2like
control_period: 0.005
timing: {single_support: 0.7, double_support: 0.1, step_height: 0.07}
initial_double_support: 1.0
final_double_support: 1.0
start:
  left:  {x: 0.0, y: 0.095, yaw_deg: 0}
  right: {x: 0.0, y: -0.095, yaw_deg: 0}
footsteps:
  - {side: right, x: 0.2, y: -0.095}
  - {side: left,  x: 0.4, y: 0.095}
  - {side: right, x: 0.6, y: -0.095}
  - {side: left,  x: 0.8, y: 0.095}
  - {side: right, x: 1.0, y: -0.095}
  - {side: left,  x: 1.0, y: 0.095}
