# A coarse version of the feasible-stepping map (5 cm, 3 yaws, 2 single-support times:
# 17 x 17 x 3 x 2 = 1,734 walks, about a minute on two cores).
name: hrp2like coarse stepping
base: left_step.yaml
grid:
  single_support: [0.7, 0.9]
  landing_yaw_deg: [-30, 0, 30]
  landing_x: {from: -0.3, to: 0.5, step: 0.05}
  landing_y: {from: -0.3, to: 0.5, step: 0.05}
