"""A Python API that feels like Python: keyword constructors, readable repr, shipped type stubs."""
import enum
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


# Every settings struct (a class with validate()) and every plain input struct of the module.
SETTINGS = sorted(n for n in dir(lm) if isinstance(getattr(lm, n), type) and hasattr(getattr(lm, n), "validate"))
INPUTS = ["Footstep", "CollisionSphere", "SoleOffset", "JointLimitOverride", "Wrench"]


def test_the_settings_structs_are_all_found():
    for cls in ("GeneratorSettings", "CheckLimits", "ControlLoopSettings", "BaseEstimatorSettings",
                "ContactSettings", "CommandSettings", "SensorNoiseSettings", "RobotConfig"):
        assert cls in SETTINGS, cls


@pytest.mark.parametrize("cls", SETTINGS + INPUTS)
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


def test_newer_structs_take_keywords():
    lim = lm.CheckLimits(slide=2e-4, expect_collision=True)
    assert lim.slide == 2e-4 and lim.expect_collision and lim.ground == lm.CheckLimits().ground
    off = lm.SoleOffset(parent_link="LLEG_LINK5", xyz=[0.0, 0.0, -0.105])  # a list for an array
    assert off.parent_link == "LLEG_LINK5" and list(off.xyz) == [0.0, 0.0, -0.105]
    jl = lm.JointLimitOverride(velocity=3.0)
    assert jl.velocity == 3.0 and math.isnan(jl.lower)
    loop = lm.ControlLoopSettings(base=lm.BaseEstimatorSettings(tilt_gain=0.3),
                                  command=lm.CommandSettings(max_offset_rate=0.1))
    assert loop.base.tilt_gain == 0.3 and loop.command.max_offset_rate == 0.1
    assert lm.ContactSettings(touchdown_force=80.0).touchdown_force == 80.0
    assert lm.SensorNoiseSettings(seed=7).seed == 7
    assert list(lm.Wrench(force=(1.0, 2.0, 3.0)).force) == [1.0, 2.0, 3.0]
    with pytest.raises(TypeError, match=r"^Wrench\(\): force must be ndarray of shape \(3,\), got \[1, 2\]$"):
        lm.Wrench(force=[1, 2])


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
    v = gen.checks().verdict(gen.footprints(), "")
    assert repr(v).startswith("WalkVerdict(checks=[CheckResult(") and "success=False" in repr(v)
    assert repr(gen.checks().last()).startswith("CycleChecks(row=1, t=0.005, ")
    assert repr(gen.plan().timing(0)).startswith("StepTiming(single_support=RoundedDuration(requested=")


def test_every_class_has_a_readable_repr():
    """No class of the module falls back to <legmotion._core.X object at 0x...> when it holds
    data: plain structs list their fields; objects with behaviour (generators, models,
    estimators) are left as they are."""
    behaviour = {"PatternGenerator", "RobotModel", "LegKinematics", "LegQp", "CogGenerator",
                 "PreviewControl", "ZmpReference", "SwingTrajectory", "SwingPath", "FootstepPlan",
                 "StiffnessSchedule", "WalkChecks", "WholeBodyModel", "BaseEstimator",
                 "ContactEstimator", "ControlLoop", "Controller", "PassThroughController",
                 "SensorModel", "ConvexPolygon", "SpherePairDamper", "JointVelocityBounds",
                 "Stabilizer", "Stepper", "SteppingController"}
    plain = []
    for name in dir(lm._core):
        cls = getattr(lm._core, name)
        if not isinstance(cls, type) or name in behaviour or issubclass(cls, enum.Enum):
            continue
        if "__repr__" not in vars(cls):
            plain.append(name)
    assert not plain, f"no readable repr: {plain}"


def test_type_stubs_and_py_typed_are_shipped():
    pkg = Path(lm.__file__).resolve().parent
    stub = pkg / "_core.pyi"
    assert (pkg / "py.typed").is_file()
    assert stub.is_file(), "nanobind_add_stub output not installed"
    text = stub.read_text()
    for name in ("class PatternGenerator", "class GeneratorSettings", "class Footstep",
                 "class Pose2", "def step(self)", "def change_footstep(", "class CheckLimits",
                 "class SoleOffset", "class JointLimitOverride", "class ControlLoopSettings"):
        assert name in text, name
    # keyword constructors typed field by field (cmake/stub_keywords.py)
    assert "def __init__(self, *, side: Side = ..., pose: Pose2 = ..., single_support: float" in text
    assert "**kwargs" not in text
    for cls in ("CheckLimits", "SoleOffset", "JointLimitOverride", "ControlLoopSettings"):
        block = text.split(f"class {cls}", 1)[1].split("\nclass ", 1)[0]
        assert "def __init__(self, *, " in block, cls  # typed keyword constructor
