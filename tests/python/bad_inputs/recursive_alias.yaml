# refused: line
name: &a [*a]
robot: hrp2like
footsteps:
  - {side: right, x: 0.1, y: -0.095}
  - {side: left, x: 0.2, y: 0.095}
