# refused: 'n\tame'
n	ame: walk
robot: hrp2like
footsteps:
- {side: right, x: 0.1, y: -0.1}
