# The second half of push_walk_survivable_impulse.yaml: 22..36 N s for the seven directions that
# survived every impulse up to 20 N s there (inward fell at 18 N s), with the stabilizer
# (7 x 8 = 56 closed-loop walks; docs/sweeps.md "Measured": pushes).
name: push_walk survivable impulse, 22-36 N s (stabilizer)
base: ../push_walk.yaml
closed_loop: {controller: stabilizer}
grid:
  push_direction: [forward, forward_inward, backward_inward, backward, backward_outward, outward,
                   forward_outward]
  push_impulse: {from: 22, to: 36, step: 2}
run: {batch: 2}
