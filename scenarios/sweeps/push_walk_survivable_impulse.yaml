# The survivable impulse of push_walk.yaml over eight directions, with the stabilizer: its push
# (3.0 s, 0.1 s long, while the right foot swings with the left standing) swept in direction and
# impulse (8 x 10 = 80 closed-loop walks of 9.7 s; docs/sweeps.md "Measured": pushes).
name: push_walk survivable impulse (stabilizer)
base: ../push_walk.yaml
closed_loop: {controller: stabilizer}
grid:
  push_direction: [forward, forward_inward, inward, backward_inward, backward, backward_outward,
                   outward, forward_outward]
  push_impulse: {from: 2, to: 20, step: 2}
run: {batch: 2}
