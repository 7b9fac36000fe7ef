"""The walking stabilizer in the closed loop (docs/stabilizer.md, docs/simulation.md): straight and
cross-legged walking stay up within the ZMP bound of issue 18 with margin, the stabilizer with
every stage off reproduces open loop, and switching each stage off shows in the metric (the F/T
ZMP against zmp_ref, closed_loop.zmp_tracking). About 20 s on an idle core."""
import numpy as np
import pytest

import legmotion

mujoco = pytest.importorskip("mujoco")
if not hasattr(legmotion, "Stabilizer"):
    pytest.skip("compiled stabilizer not built", allow_module_level=True)

from legmotion.closed_loop import ClosedLoopSettings, run_closed_loop  # noqa: E402
from legmotion.scenario import load_scenario  # noqa: E402
import os  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

# Three straight steps (a short walk for the stage tests): the closed-loop tests' walk.
from test_closed_loop import TWO_STEPS as SHORT  # noqa: E402

STAGES = ("foot_damping", "force_difference", "sag_compensation", "landing_admittance",
          "dcm_feedback", "distribution")
ALL_OFF = {s: False for s in STAGES}


def _run(scenario, controller="stabilizer", **stab):
    st = ClosedLoopSettings()
    st.stabilizer = dict(stab)
    return run_closed_loop(scenario, None, controller=controller, settings=st)


def _rms(res):
    return res.report["closed_loop"]["zmp_tracking"]["rms"]


@pytest.fixture(scope="module")
def short(tmp_path_factory):
    p = tmp_path_factory.mktemp("stab") / "three_steps.yaml"
    p.write_text(SHORT)
    return load_scenario(str(p))


@pytest.fixture(scope="module")
def short_runs(short):
    runs = {"open": _run(short, "pass_through"), "full": _run(short)}
    for s in STAGES:
        runs[s] = _run(short, **{s: False})
    return runs


@pytest.mark.parametrize("name,bound", [("straight_walking", 0.03), ("cross_legged", 0.03)])
def test_walks_stay_up_within_the_zmp_bound(name, bound):
    # Issue 18's floors: stays up, tilt below 1 deg, at most 3 cm RMS (measured 2.6 and 2.2 cm:
    # docs/simulation.md), lower than open loop (10.0 and 3.9 cm).
    res = _run(load_scenario(os.path.join(ROOT, "scenarios", name + ".yaml")))
    assert res.success, res.failure
    assert res.report["simulation"]["stayed_up"]
    assert res.report["simulation"]["metrics"]["max_tilt_deg"] < 1.0
    rms = _rms(res)
    assert rms <= bound - 0.002, rms
    assert res.report["closed_loop"]["controller"] == "stabilizer"
    assert res.report["closed_loop"]["stabilizer"]["dcm_gain"] == pytest.approx(3.0)


def test_every_stage_off_reproduces_open_loop(short, short_runs):
    # No stage: the stabilizer asks for nothing, the command is the reference, the simulation
    # is the pass-through one to rounding.
    off = _run(short, **ALL_OFF)
    ref = short_runs["open"]
    for key in ("gt_waist_x", "gt_waist_y", "gt_waist_z", "meas_zmp_x", "meas_zmp_y", "cmd_q_" +
                off.report["robot"]["joint_names"][3]):
        np.testing.assert_allclose(off.columns[key], ref.columns[key], atol=1e-9, err_msg=key)
    assert _rms(off) == pytest.approx(_rms(ref), abs=1e-9)
    assert np.max(np.abs(off.columns["cmd_support_tilt_pitch"])) == 0.0


def test_the_stabilizer_beats_open_loop_on_the_short_walk(short_runs):
    assert short_runs["full"].report["simulation"]["stayed_up"]
    assert _rms(short_runs["full"]) < 0.6 * _rms(short_runs["open"])


@pytest.mark.parametrize("stage", STAGES)
def test_each_stage_switched_off_shows_in_the_metric(short_runs, stage):
    full, off = _rms(short_runs["full"]), _rms(short_runs[stage])
    # Each stage changes the metric by more than 1 mm RMS (its numbers: docs/stabilizer.md).
    assert abs(off - full) > 1e-3, (stage, full, off)
    assert short_runs[stage].report["closed_loop"]["stabilizer"][stage] is False


def test_the_admittance_gains_follow_the_measured_compliance(short):
    # Servos 3x softer (the robustness variant): the stance leg sags 3x more per newton, the
    # stabilizer measures it and scales D, D_z, D_l down (docs/stabilizer.md), which tracks the
    # ZMP better than the gains of the stiff servos.
    from dataclasses import replace
    from legmotion.simulate import SimulationSettings

    sim = SimulationSettings()
    sim = replace(sim, kp=sim.kp / 3.0, kd=sim.kd / 3.0)
    runs = {}
    for scaling in (True, False):
        st = ClosedLoopSettings(simulation=sim)
        st.stabilizer = {"compliance_scaling": scaling}
        runs[scaling] = run_closed_loop(short, None, controller="stabilizer", settings=st)
    cl = runs[True].report["closed_loop"]
    assert cl["stabilizer_compliance"] == pytest.approx(3 * 2.0e-7, rel=0.25)
    assert cl["stabilizer_gain_scale"] == pytest.approx(1 / 3, rel=0.25)
    assert runs[False].report["closed_loop"]["stabilizer_gain_scale"] == 1.0
    assert runs[True].report["simulation"]["stayed_up"]
    assert _rms(runs[True]) < _rms(runs[False]) - 2e-3, (_rms(runs[True]), _rms(runs[False]))


def test_nominal_servos_keep_the_reference_gains(short_runs):
    # The reference compliance is the stiff servos' own: the gains stay within 10 % of the table.
    assert short_runs["full"].report["closed_loop"]["stabilizer_gain_scale"] == pytest.approx(1.0, abs=0.1)


def test_unknown_stabilizer_setting_is_refused(short):
    with pytest.raises(ValueError, match="stabilizer.no_such_gain"):
        _run(short, no_such_gain=1.0)
