"""A control loop with legmotion: footsteps appended and changed while walking.

Every 5 ms cycle calls PatternGenerator.step() and would send out.q to the joint servos. A
"joystick" here appends a footstep whenever fewer than two are queued and, once, moves a
footstep in the middle of its swing; realized footprints are reported back as they change.

usage: python examples/online_loop.py [--steps N]
"""
import argparse
import math

import numpy as np

import legmotion as lm
from legmotion.robot_config import load_robot_config


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=6, help="footsteps to walk (default 6)")
    args = ap.parse_args(argv)

    robot, _ = load_robot_config("hrp2like")
    gen = lm.PatternGenerator(robot, lm.GeneratorSettings(), start_left=lm.Pose2(x=0.0, y=0.095),
                              start_right=lm.Pose2(x=0.0, y=-0.095), initial_double_support=0.6,
                              final_double_support=1.0)
    planned = 0

    def plan_next():
        nonlocal planned
        side = lm.Side.Right if planned % 2 == 0 else lm.Side.Left
        y = -0.095 if side == lm.Side.Right else 0.095
        gen.add_footstep(lm.Footstep(side=side, pose=lm.Pose2(x=0.15 * (planned + 1), y=y)))
        planned += 1

    plan_next()
    plan_next()
    changed = False
    worst_us, cycles = 0.0, 0
    while not gen.finished():
        # The joystick keeps two footsteps ahead of the one being swung.
        if planned < args.steps and planned - gen.steps_completed() < 3:
            plan_next()
        out = gen.step()
        cycles += 1
        worst_us = max(worst_us, out.time_us.total)
        if not changed and out.phase.kind == lm.PhaseKind.Single and out.phase.step == 2 and \
                out.t - out.phase.t_start > 0.3:
            status = gen.change_footstep(2, lm.Pose2(x=0.47, y=-0.12, yaw=math.radians(10)))
            print(f"t={out.t:.3f} moved footstep 2 mid-swing: {status.name}")
            changed = True
        if out.footprints_changed:
            fp = gen.footprints()[2]
            print(f"t={out.t:.3f} footprint 2 realized at ({fp.realized.x:.3f}, {fp.realized.y:.3f})")
        assert np.all(np.isfinite(out.q))
    if gen.failure():
        print("walk failed:", gen.failure())
        return 1
    print(f"walked {gen.steps_completed()} steps in {cycles} cycles; slowest cycle {worst_us:.0f} us")
    for fp in gen.footprints():
        print(f"  step {fp.step} {fp.side.name:5s} given ({fp.given.x:.3f}, {fp.given.y:.3f}) "
              f"realized ({fp.realized.x:.3f}, {fp.realized.y:.3f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
