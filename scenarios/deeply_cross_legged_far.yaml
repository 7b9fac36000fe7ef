# Deeply cross-legged walking with landings beyond reach (issue 13, the paper's Fig. 17): the
# second and third footprints are crossed farther than hrp2like's knees allow (the right sole
# 3.5 cm left of the left sole's centre line, the left sole 3.5 cm right of the right sole's
# centre line), with 0.8 s single support. Landing modification B (Eq. 10-11) finds them
# unreachable only in the final approach of the swing; told that late, the COG generator swings
# the ZMP out of the support polygon. Landing prediction (GeneratorSettings::landing_prediction,
# docs/pipeline.md) runs the generator's own stages ahead and moves them when a landing is set.
name: deeply cross-legged walking, landings beyond reach
robot: hrp2like
timing: {single_support: 0.8, double_support: 0.1, step_height: 0.07}
initial_double_support: 1.0
final_double_support: 1.0
start:
  left:  {x: 0.0, y: 0.095, yaw_deg: 0}
  right: {x: 0.0, y: -0.095, yaw_deg: 0}
footsteps:
  - {side: left,  x: 0.30, y: 0.03}
  - {side: right, x: 0.60, y: 0.07}
  - {side: left,  x: 0.90, y: -0.02}
  - {side: right, x: 1.20, y: -0.10}
  - {side: left,  x: 1.20, y: 0.09}
