"""The stepper from Python: keyword settings, refused settings named, a decision per cycle."""
import numpy as np
import pytest

import legmotion as lm
from legmotion.robot_config import load_robot_config


def test_stepper_moves_the_swinging_landing_with_the_dcm_error():
    cfg, _ = load_robot_config("hrp2like")
    gen = lm.PatternGenerator(cfg, lm.GeneratorSettings(), lm.Pose2(0, 0.095, 0), lm.Pose2(0, -0.095, 0), 1.0, 1.0)
    for i in range(2):
        f = lm.Footstep()
        f.side = lm.Side.Right if i % 2 == 0 else lm.Side.Left
        f.pose = lm.Pose2(0.2 * (i + 1), -0.095 if i % 2 == 0 else 0.095, 0.0)
        f.single_support, f.double_support = 0.8, 0.1
        gen.add_footstep(f)
    # the kinematic generator has no stabilizer: no CoP room (cop_margin beyond the sole)
    stepper = lm.Stepper(gen, lm.StepperSettings(allow_crossing=False, cop_margin=1.0))
    t0 = gen.plan().step_start(0)
    active = []
    while not gen.finished():
        t = gen.time() - t0
        e = np.array([0.01, 0.0]) * np.exp(stepper.omega * (t - 0.15)) if 0.15 < t and gen.steps_completed() == 0 \
            else np.zeros(2)
        d = stepper.update(e)
        if d.active and d.step == 0:
            active.append((d.landing.x, d.crossing))
        gen.step()
    assert not gen.failure()
    assert active and not any(c for _, c in active)
    assert gen.footprints()[0].realized.x > 0.23  # lengthened by the forward error
    assert "StepperDecision(" in repr(stepper.decision())
    with pytest.raises(ValueError, match="max_forward"):
        lm.Stepper(gen, lm.StepperSettings(max_forward=-1.0))
