# refused: footsteps[1].yaw_deg
robot: hrp2like
footsteps:
  - {side: right, x: 0.1, y: -0.095}
  - {side: left, x: 0.2, y: 0.095, yaw_deg: 1e155}
