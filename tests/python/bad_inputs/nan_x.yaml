# refused: footsteps[0].x
robot: hrp2like
footsteps:
  - {side: right, x: .nan, y: -0.095}
  - {side: left, x: 0.2, y: 0.095}
