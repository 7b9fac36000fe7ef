# Reactive footstep changes (Sec. I, II: the next landing position may change at any cycle): a
# straight walk whose footsteps are changed while walking. Timeline: standing until 1.0 s, then
# step i swings during [1.0 + 0.8 i, 1.7 + 0.8 i] s and lands at its end.
#   - step 1 is moved twice during its own swing (the second change replaces the first);
#   - step 2 is moved before its swing starts, then once more in the last moments of its swing,
#     too late to be followed (reported as frozen, not an error);
#   - step 0 is changed after it landed (reported as already landed).
name: footstep changes in mid-swing
robot: hrp2like
timing: {single_support: 0.7, double_support: 0.1, step_height: 0.07}
initial_double_support: 1.0
final_double_support: 1.0
footsteps:
  - {side: right, x: 0.15, y: -0.095}
  - {side: left,  x: 0.30, y: 0.095}
  - {side: right, x: 0.45, y: -0.095}
  - {side: left,  x: 0.60, y: 0.095}
  - {side: right, x: 0.60, y: -0.095}
events:
  - {time: 1.95, step: 1, x: 0.33, y: 0.11, yaw_deg: 5}     # 0.15 s into step 1's swing
  - {time: 2.10, step: 1, x: 0.35, y: 0.12, yaw_deg: 10}    # mid-swing, replaces the previous
  - {time: 2.30, step: 2, x: 0.48, y: -0.10}                 # before step 2 swings
  - {time: 3.28, step: 2, x: 0.50, y: -0.12}                 # 0.02 s before step 2 lands
  - {time: 2.50, step: 0, x: 0.20, y: -0.095}                # step 0 landed at 1.7 s
