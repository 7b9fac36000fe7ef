# Deeply cross-legged walking with the conventional swing planner (Fig. 10, dotted paths): the
# footsteps of deeply_cross_legged.yaml with straight swing paths. In the second step the right
# foot tries to pass the left side of the left leg, the collision constraints stop it short of
# its landing position and the walk fails (exit status 1: the expected outcome).
name: deeply cross-legged walking, straight swing paths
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
  - {side: left,  x: 0.90, y: 0.02}
  - {side: right, x: 1.20, y: -0.10}
  - {side: left,  x: 1.20, y: 0.09}
generator:                            # the conventional generator: no landing modification
  swing_planner: straight
  landing_modification: false
