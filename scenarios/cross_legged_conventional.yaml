# Cross-legged walking with the conventional generator (Fig. 4): the footsteps of
# cross_legged.yaml, no collision avoidance, straight swing paths, no landing modification.
# The feet collide: shared/tools/check_run.py passes it only with --expect-collision, and
# `expect_collision: true`: the run is still no success (exit 1, the collision in `failure`), and
# report.json's `expectation_met` checks what --expect-collision checks (the baseline reproduces
# the paper's collision).
name: cross-legged walking, conventional generator
robot: hrp2like
expect_collision: true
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
generator:
  collision_avoidance: false
  swing_planner: straight
  landing_modification: false
