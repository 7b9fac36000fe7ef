"""Landing prediction (issue 13) on the random ill-placed walks of test_pattern_generator.py:
with the look-ahead on, at least as many walks complete and pass their in-process verdict as
with it off in the same build, and no walk reports success while one of its checks fails."""
import pytest

import legmotion as lm

from test_pattern_generator import SEEDS, random_walk, robot  # noqa: F401 (fixture)


def _outcome(cfg, model, seed, prediction):
    s = lm.GeneratorSettings()
    s.landing_prediction = prediction
    keep = []
    completed, failure, _ = random_walk(cfg, model, seed, s, keep)
    gen = keep[0]
    verdict = gen.checks().verdict(gen.footprints(), failure)
    enforced_ok = all(c.passed for c in verdict.checks if c.enforced)
    # The worst defect: success with a failing check (or without completing).
    assert verdict.success == (completed and verdict.completed and enforced_ok), \
        (seed, prediction, [c.as_dict() for c in verdict.checks if not c.passed])
    predicted = sum(1 for f in gen.footprints() if f.by_prediction)
    for f in gen.footprints():
        assert f.by_reach or not f.by_prediction  # a predicted landing reports modified_by: reach
    return bool(verdict.success), predicted


@pytest.fixture(scope="module")
def outcomes(robot):  # noqa: F811
    cfg, _, model = robot
    return {(seed, on): _outcome(cfg, model, seed, on) for seed in SEEDS for on in (True, False)}


def test_prediction_passes_at_least_as_many_random_walks(outcomes):
    on = [s for s in SEEDS if outcomes[(s, True)][0]]
    off = [s for s in SEEDS if outcomes[(s, False)][0]]
    assert len(on) >= len(off), {"on": on, "off": off}


def test_prediction_moves_landings_on_some_random_walks(outcomes):
    assert sum(outcomes[(s, True)][1] for s in SEEDS) > 0
    assert all(outcomes[(s, False)][1] == 0 for s in SEEDS)
