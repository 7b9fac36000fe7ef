# refused: footsteps[0].single_support
robot: hrp2like
footsteps:
  - {side: right, x: 0.1, y: -0.095, single_support: 1e6}
  - {side: left, x: 0.2, y: 0.095}
