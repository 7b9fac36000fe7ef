# Wide step turning (Fig. 1, 11, 12, 14): a 110 deg turn to the left in three steps about the
# centre of the initial stance. The left leg opens 55 deg, the right closes 55 deg past it (toes
# towards the left sole), then the left aligns parallel. The given footprints of the first and
# second steps overlap the support sole; the minimum translation of Sec. V-A removes the
# overlaps (modified_by: overlap, 0.03 m margin). The knees come close while the right leg
# closes: the waist height is a soft constraint (Eq. 12) so the waist may rise to keep them apart.
# Positions: the nominal soles (0, +-0.095) rotated by the yaw about the origin.
name: wide step turning
robot: hrp2like
timing: {single_support: 0.8, double_support: 0.1, step_height: 0.05}
initial_double_support: 1.0
final_double_support: 1.0
start:
  left:  {x: 0.0, y: 0.095, yaw_deg: 0}
  right: {x: 0.0, y: -0.095, yaw_deg: 0}
footsteps:
  - {side: left,  x: -0.077820, y: 0.054490, yaw_deg: 55}    # R(55) (0, 0.095)
  - {side: right, x: 0.089271,  y: 0.032492, yaw_deg: 110}   # R(110) (0, -0.095)
  - {side: left,  x: -0.089271, y: -0.032492, yaw_deg: 110}  # R(110) (0, 0.095)
generator:
  soft_waist_height: true
