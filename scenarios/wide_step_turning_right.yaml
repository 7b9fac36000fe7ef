# Wide step turning to the right: the mirror image of wide_step_turning.yaml (y -> -y, yaw ->
# -yaw, left <-> right), a 110 deg turn to the right in three steps about the centre of the
# initial stance. The right leg opens 55 deg, the left closes 55 deg past it, then the right
# aligns parallel. As in the left turn, the given footprints of the first and second steps
# overlap the support sole and the waist height is a soft constraint (Eq. 12).
# Positions: the nominal soles (0, +-0.095) rotated by the yaw about the origin.
name: wide step turning to the right
robot: hrp2like
timing: {single_support: 0.8, double_support: 0.1, step_height: 0.05}
initial_double_support: 1.0
final_double_support: 1.0
start:
  left:  {x: 0.0, y: 0.095, yaw_deg: 0}
  right: {x: 0.0, y: -0.095, yaw_deg: 0}
footsteps:
  - {side: right, x: -0.077820, y: -0.054490, yaw_deg: -55}   # R(-55) (0, -0.095)
  - {side: left,  x: 0.089271,  y: -0.032492, yaw_deg: -110}  # R(-110) (0, 0.095)
  - {side: right, x: -0.089271, y: 0.032492,  yaw_deg: -110}  # R(-110) (0, -0.095)
generator:
  soft_waist_height: true
