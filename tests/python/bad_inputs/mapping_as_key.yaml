# refused: footsteps[0]
robot: hrp2like
footsteps:
  - {side: right, x: 0.1, y: -0.095, {a: 1}: 2}
