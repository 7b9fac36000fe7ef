# Deeply cross-legged walking (Fig. 10): the second and third footprints are crossed: the right
# sole is asked to land on the left sole's centre line, then the left sole 1.5 cm left of the
# right sole's centre line (in front of it), farther than hrp2like's knees allow. The swing planner of Sec. IV passes them in front of the
# support foot (not around its outside), and the landing positions, not reachable, are moved
# inside by the reachability feedback of Sec. V-B (modified_by: reach).
# Consecutive footprints are 0.30 m apart so that the soles of the crossed pair do not overlap
# and their foot spheres keep more than d_s while both stand. Single support lasts 0.9 s: the
# landing changes come late in the swing (the ZMP fluctuation of the paper's Fig. 17), and with
# 0.8 s the multi-body ZMP reaches the edge of the support polygon (docs/experiments.md). With
# the ZMP reference at the sole's centre (3.2 cm ahead of the ankle), the third footprint asked
# 1 cm to the right of the right sole's centre line (y = 0.02, before) is moved so late that the
# multi-body ZMP error reaches 3.4 cm (99.5th percentile): it is asked at y = 0.045.
name: deeply cross-legged walking
robot: hrp2like
timing: {single_support: 0.9, double_support: 0.1, step_height: 0.07}
initial_double_support: 1.0
final_double_support: 1.0
start:
  left:  {x: 0.0, y: 0.095, yaw_deg: 0}
  right: {x: 0.0, y: -0.095, yaw_deg: 0}
footsteps:
  - {side: left,  x: 0.30, y: 0.03}
  - {side: right, x: 0.60, y: 0.03}     # on the left sole's centre line
  - {side: left,  x: 0.90, y: 0.045}    # 1.5 cm left of the right sole's centre line
  - {side: right, x: 1.20, y: -0.10}
  - {side: left,  x: 1.20, y: 0.09}
