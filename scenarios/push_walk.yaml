# Push walk (issue 19): straight walking on hrp2like, eight 0.2 m steps, 0.8 s single support,
# 0.1 s double support, the first with the right foot; the walk of the survival test and the
# survivable-impulse search (docs/simulation.md, "Pushes"). `pushes:` acts in the closed-loop
# simulation only (legmotion simulate --closed-loop); `legmotion run` ignores it.
name: push walk
robot: hrp2like
control_period: 0.005
timing: {single_support: 0.8, double_support: 0.1, step_height: 0.07}
initial_double_support: 1.0
final_double_support: 1.5
start:
  left:  {x: 0.0, y: 0.095, yaw_deg: 0}
  right: {x: 0.0, y: -0.095, yaw_deg: 0}
footsteps:
  - {side: right, x: 0.2, y: -0.095}
  - {side: left,  x: 0.4, y: 0.095}
  - {side: right, x: 0.6, y: -0.095}
  - {side: left,  x: 0.8, y: 0.095}
  - {side: right, x: 1.0, y: -0.095}
  - {side: left,  x: 1.2, y: 0.095}
  - {side: right, x: 1.4, y: -0.095}
  - {side: left,  x: 1.6, y: 0.095}
# A lateral push while the right foot swings (the third step, left foot standing): 20 N for
# 0.1 s toward the standing leg (2 N s).
pushes:
  - {time: 3.0, fx: 0.0, fy: 20.0, duration: 0.1}
