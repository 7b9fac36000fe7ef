# Cross-legged walking on Unitree G1 (the paper's Fig. 4-5 on another robot): the soles land with
# their centre lines 0.044 m apart, less than a sole width (0.075 m), so a swing foot that went
# straight to its landing would hit the support foot; with collision avoidance it goes around.
# Single support 1.0 s: at 0.8 s the swing leg's inertia moves the multi-body ZMP 1.5 cm out of
# the narrow (7.5 cm) sole.
# Consecutive footprints are 0.25 m apart: one sole length (0.207 m) plus 4 cm, so that the
# spheres of the front foot, which stay inside its sole, keep d_s + 1 cm from those of the rear one.
name: g1 cross-legged walking
robot: g1
timing: {single_support: 1.0, double_support: 0.1, step_height: 0.05}
footsteps:
  - {side: right, x: 0.25, y: -0.022}
  - {side: left,  x: 0.50, y: 0.022}
  - {side: right, x: 0.75, y: -0.022}
  - {side: left,  x: 1.00, y: 0.022}
  - {side: right, x: 1.00, y: -0.118}    # back to the nominal stance
