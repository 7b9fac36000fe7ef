# refused: events[0].x
robot: hrp2like
footsteps:
  - {side: right, x: 0.1, y: -0.095}
  - {side: left, x: 0.2, y: 0.095}
events:
  - {time: 1.0, step: 0, x: -1e5, y: 0.1}
