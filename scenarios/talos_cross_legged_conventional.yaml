# Cross-legged walking on Talos with the conventional generator (the paper's Fig. 4): the
# footsteps of talos_cross_legged.yaml, no collision avoidance, straight swing paths, no landing
# modification. The feet collide: shared/tools/check_run.py passes it only with --expect-collision.
name: talos cross-legged walking, conventional generator
robot: talos
expect_collision: true     # the baseline collides by design: legmotion's verdict and check_run.py expect it
timing: {single_support: 0.8, double_support: 0.1, step_height: 0.05}
footsteps:
  - {side: right, x: 0.28, y: -0.04}
  - {side: left,  x: 0.56, y: 0.04}
  - {side: right, x: 0.84, y: -0.04}
  - {side: left,  x: 0.84, y: 0.13}
generator:
  collision_avoidance: false
  swing_planner: straight
  landing_modification: false
