"""Push recovery by stepping in the closed loop (issue 20; docs/push_recovery.md): the
``stepper`` controller (stabilizer + stepper) is selectable by name, from the CLI and in
push_trial; an inward push at mid single support of the third step of push_walk.yaml that the
crossing-forbidden stepper does not survive is survived with crossing allowed, legs apart and
every in-process check true; the stepper never sends a change the generator refuses."""
import os
import subprocess
import sys

import pytest

import legmotion

mujoco = pytest.importorskip("mujoco")
if not hasattr(legmotion, "SteppingController"):
    pytest.skip("compiled stepping controller not built", allow_module_level=True)

from legmotion.push_recovery import stepper_settings  # noqa: E402
from legmotion.scenario import load_scenario  # noqa: E402
from legmotion.survival import SURVIVAL_LIMITS, push_trial  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PUSH_WALK = os.path.join(ROOT, "scenarios", "push_walk.yaml")
#: mid single support of the third step (right foot swinging, 2.8-3.6 s): a 0.1 s push centred
#: on 3.2 s (docs/push_recovery.md, "The table")
PUSH_TIME = 3.15


def test_stepper_settings_take_forbid_crossing_and_refuse_unknown_names():
    assert stepper_settings(legmotion, {"forbid_crossing": True}).allow_crossing is False
    assert stepper_settings(legmotion, {}).allow_crossing is True
    with pytest.raises(ValueError, match="stepper.nope"):
        stepper_settings(legmotion, {"nope": 1})
    with pytest.raises(ValueError, match="max_forward"):
        stepper_settings(legmotion, {"max_forward": -1.0})


def test_cli_refuses_stepper_options_without_the_stepper(tmp_path):
    exe = os.path.join(os.path.dirname(sys.executable), "legmotion")
    r = subprocess.run([exe, "simulate", PUSH_WALK, "--closed-loop", "--controller", "stabilizer",
                        "--forbid-crossing", "-o", str(tmp_path / "o")], capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    assert "--forbid-crossing" in r.stderr


def test_inward_push_survived_with_crossing_allowed_not_with_crossing_forbidden():
    sc = load_scenario(PUSH_WALK)
    allowed = push_trial(sc, "inward", PUSH_TIME, 14.0, controller="stepper")
    forbidden = push_trial(sc, "inward", PUSH_TIME, 14.0, controller="stepper", stepper={"forbid_crossing": True})
    assert not forbidden["survived"]
    assert allowed["survived"], allowed
    assert allowed["checks_ok"] is True
    la = allowed["legs_apart"]
    assert la["min_distance"] >= la["bound"] == pytest.approx(0.03 - SURVIVAL_LIMITS["distance_margin"])
    for r in (allowed, forbidden):  # no change refused by the generator (Frozen, AlreadyLanded)
        assert r["stepper"]["stats"]["refused"] == 0
        assert r["stepper"]["settings"]["allow_crossing"] is (r is allowed)
