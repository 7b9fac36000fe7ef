# Cross-legged walking (Fig. 4, 5, 6, 7, 13, 15, 16): the soles land close to one line
# (0.08 m between their centre lines, less than a sole width of 0.138 m), so a swing foot that
# went straight to its landing position would hit the support foot. With collision avoidance
# the swing leg is pushed outside.
# Consecutive footprints are 0.28 m apart: closer ones would overlap (soles 0.217 m long), and
# at 0.28 m the heel sphere of the front foot keeps about 0.04 m (> d_s) from the toe sphere of
# the rear one while both stand.
name: cross-legged walking
robot: hrp2like
timing: {single_support: 0.8, double_support: 0.1, step_height: 0.07}
initial_double_support: 1.0
final_double_support: 1.0
start:
  left:  {x: 0.0, y: 0.095, yaw_deg: 0}
  right: {x: 0.0, y: -0.095, yaw_deg: 0}
footsteps:
  - {side: right, x: 0.28, y: -0.04}
  - {side: left,  x: 0.56, y: 0.04}
  - {side: right, x: 0.84, y: -0.04}
  - {side: left,  x: 1.12, y: 0.04}
  - {side: right, x: 1.26, y: -0.13}    # back to a normal stance width, 0.17 m from the left sole
  - {side: left,  x: 1.26, y: 0.06}
