"""A Python API that feels like Python: keyword constructors, readable repr, shipped type stubs."""
import math
from pathlib import Path

import pytest

import legmotion as lm
from legmotion.robot_config import load_robot_config


def test_keyword_constructors_set_the_fields():
    p = lm.Pose2(x=0.2, y=-0.1, yaw=0.5)
    assert (p.x, p.y, p.yaw) == (0.2, -0.1, 0.5)
    assert (lm.Pose2().x, lm.Pose2(y=1.0).y, lm.Pose2(1.0, 2.0).yaw) == (0.0, 1.0, 0.0)
    f = lm.Footstep(side=lm.Side.Left, pose=p, single_support=0.9, step_height=0.04)
    assert f.side == lm.Side.Left and f.pose.x == 0.2 and f.single_support == 0.9
    assert f.double_support == lm.Footstep().double_support  # the others at their defaults
    s = lm.GeneratorSettings(safety_distance=0.04, collision_avoidance=False)
    d = lm.GeneratorSettings()
    assert s.safety_distance == 0.04 and s.collision_avoidance is False
    assert s.damping == d.damping and s.control_period == d.control_period


@pytest.mark.parametrize("cls", ["GeneratorSettings", "Footstep", "LegQpSettings", "SwingSettings",
                                 "SphereDamperParameters", "JointDamperParameters",
                                 "StiffnessScheduleSettings", "CollisionSphere"])
def test_every_settings_struct_takes_its_fields_as_keywords(cls):
    t = getattr(lm, cls)
    default = t()
    fields = [n for n, v in vars(t).items() if isinstance(v, property) and not n.startswith("_")]
    assert fields
    kw = {n: getattr(default, n) for n in fields}
    again = t(**kw)
    for n in fields:  # values compare by repr (nested structs of other helpers may lack __eq__)
        a, b = getattr(again, n), getattr(default, n)
        if " object at 0x" not in repr(a):
            assert repr(a) == repr(b), n


def test_unknown_keywords_and_wrong_types_are_type_errors():
    with pytest.raises(TypeError, match="safety_distanse"):
        lm.GeneratorSettings(safety_distanse=0.03)
    with pytest.raises(TypeError):
        lm.GeneratorSettings(safety_distance="far")
    with pytest.raises(TypeError):
        lm.Footstep(side="left")


def test_reprs_are_readable():
    assert repr(lm.Pose2(x=0.2, y=-0.1)) == "Pose2(x=0.2, y=-0.1, yaw=0.0)"
    r = repr(lm.Footstep(side=lm.Side.Right, pose=lm.Pose2(x=0.1, y=-0.095)))
    assert r.startswith("Footstep(side=Side.Right, pose=Pose2(x=0.1, y=-0.095, yaw=0.0), single_support=")
    r = repr(lm.GeneratorSettings())
    assert r.startswith("GeneratorSettings(control_period=0.005, ") and "safety_distance=0.03" in r
    assert "\n" not in r


def test_outputs_have_readable_reprs():
    robot, _ = load_robot_config("hrp2like")
    gen = lm.PatternGenerator(robot, lm.GeneratorSettings(), start_left=lm.Pose2(x=0.0, y=0.095),
                              start_right=lm.Pose2(x=0.0, y=-0.095))
    gen.add_footstep(lm.Footstep(side=lm.Side.Right, pose=lm.Pose2(x=0.1, y=-0.095)))
    out = gen.step()
    r = repr(out)
    assert r.startswith("CycleOutput(t=0.005, ") and "q=[" in r and "\n" not in r
    assert "support=Side." in r and "time_us=StageTimes(" in r
    fp = repr(gen.footprints()[0])
    assert fp.startswith("RealizedFootstep(step=0, side=Side.Right, given=Pose2(x=0.1, y=-0.095")
    assert repr(out.phase).startswith("PhaseInfo(kind=PhaseKind.InitialDouble, step=")
    assert math.isfinite(out.t)


def test_type_stubs_and_py_typed_are_shipped():
    pkg = Path(lm.__file__).resolve().parent
    stub = pkg / "_core.pyi"
    assert (pkg / "py.typed").is_file()
    assert stub.is_file(), "nanobind_add_stub output not installed"
    text = stub.read_text()
    for name in ("class PatternGenerator", "class GeneratorSettings", "class Footstep",
                 "class Pose2", "def step(self)", "def change_footstep("):
        assert name in text, name
    # keyword constructors typed field by field (cmake/stub_keywords.py)
    assert "def __init__(self, *, side: Side = ..., pose: Pose2 = ..., single_support: float" in text
    assert "**kwargs" not in text
