# Base scenario of the feasible-stepping map: one left step from the standing stance. The
# sweep moves the left landing (relative to the standing right sole); the short initial and
# final double supports keep each walk cheap (0.3 s + 0.7 s + 0.1 s + 0.1 s = 240 cycles) and
# still pass every check on the nominal step (docs/sweeps.md).
name: left step from the standing stance
robot: hrp2like
control_period: 0.005
timing: {single_support: 0.7, double_support: 0.1, step_height: 0.07}
initial_double_support: 0.3
final_double_support: 0.1
start:
  left:  {x: 0.0, y: 0.095, yaw_deg: 0}
  right: {x: 0.0, y: -0.095, yaw_deg: 0}
footsteps:
  - {side: left, x: 0.2, y: 0.095}
