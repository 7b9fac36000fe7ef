# The hrp2like feasible-stepping map (docs/sweeps.md): a left step from the standing stance,
# landing x -0.3..0.5 m, y -0.3..0.5 m at 1 cm, yaw -60..60 deg at 15 deg, relative to the
# standing right sole: 81 x 81 x 9 = 59,049 walks. On demand (not in CI):
#   legmotion sweep scenarios/sweeps/hrp2like_feasible_stepping.yaml --out runs/map
name: hrp2like feasible stepping
base: left_step.yaml
step: 0
grid:
  landing_yaw_deg: {from: -60, to: 60, step: 15}
  landing_x: {from: -0.3, to: 0.5, step: 0.01}
  landing_y: {from: -0.3, to: 0.5, step: 0.01}
run:
  batch: 32
