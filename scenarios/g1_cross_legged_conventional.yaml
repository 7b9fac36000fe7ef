# Cross-legged walking on Unitree G1 with the conventional generator (the paper's Fig. 4): the
# footsteps of g1_cross_legged.yaml, no collision avoidance, straight swing paths, no landing
# modification. The feet collide: shared/tools/check_run.py passes it only with --expect-collision.
name: g1 cross-legged walking, conventional generator
robot: g1
expect_collision: true     # the baseline collides by design: legmotion's verdict and check_run.py expect it
timing: {single_support: 1.0, double_support: 0.1, step_height: 0.05}
footsteps:
  - {side: right, x: 0.25, y: -0.022}
  - {side: left,  x: 0.50, y: 0.022}
  - {side: right, x: 0.75, y: -0.022}
  - {side: left,  x: 1.00, y: 0.022}
  - {side: right, x: 1.00, y: -0.118}
generator:
  collision_avoidance: false
  swing_planner: straight
  landing_modification: false
