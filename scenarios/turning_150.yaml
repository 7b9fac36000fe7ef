# A 150 deg turn to the left in four steps about the centre of the initial stance (issue 14):
# the left leg opens 50 deg, the right closes 50 deg past it, the left opens again and the right
# aligns parallel, the feet 50 deg apart in every double support. With both feet fixed the waist
# keeps the hip yaws near their limits: the waist-yaw relaxation (docs/solver.md) lets the waist
# lag its reference there. Overlapping given footprints are moved by the minimum translation
# (Sec. V-A); the waist height is a soft constraint (Eq. 12), as in wide_step_turning.yaml.
# Positions: the nominal soles (0, +-0.095) rotated by the yaw about the origin.
name: 150 degree turn in four steps
robot: hrp2like
timing: {single_support: 0.8, double_support: 0.1, step_height: 0.05}
initial_double_support: 1.0
final_double_support: 1.0
start:
  left:  {x: 0.0, y: 0.095, yaw_deg: 0}
  right: {x: 0.0, y: -0.095, yaw_deg: 0}
footsteps:
  - {side: left,  x: -0.072774, y: 0.061065,  yaw_deg: 50}    # R(50) (0, 0.095)
  - {side: right, x: 0.093557,  y: 0.016497,  yaw_deg: 100}   # R(100) (0, -0.095)
  - {side: left,  x: -0.047500, y: -0.082272, yaw_deg: 150}   # R(150) (0, 0.095)
  - {side: right, x: 0.047500,  y: 0.082272,  yaw_deg: 150}   # R(150) (0, -0.095)
generator:
  soft_waist_height: true
