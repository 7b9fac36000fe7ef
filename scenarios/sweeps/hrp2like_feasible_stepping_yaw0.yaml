# One yaw (0 deg) of the hrp2like feasible-stepping map (hrp2like_feasible_stepping.yaml): 81 x 81 =
# 6,561 walks, a ninth of the map, to predict its time (docs/sweeps.md). On demand (not in CI):
#   legmotion sweep scenarios/sweeps/hrp2like_feasible_stepping_yaw0.yaml --out runs/map_yaw0
name: hrp2like feasible stepping, yaw 0
base: left_step.yaml
step: 0
grid:
  landing_yaw_deg: [0]
  landing_x: {from: -0.3, to: 0.5, step: 0.01}
  landing_y: {from: -0.3, to: 0.5, step: 0.01}
run:
  batch: 32
