"""The documented input bounds (include/legmotion/input_bounds.hpp, docs/scenario-format.md
"Bounds") hold for the Python/C++ API as for the scenario loader: one set of constants, the API
refuses with a ValueError naming the field what a scenario file is refused for (issue 11)."""
import math

import pytest

import legmotion as lm
from legmotion import robot_config, scenario
from legmotion.robot_config import load_robot_config

B = lm._core.bounds


def test_the_loaders_use_the_core_constants():
    assert scenario.MAX_COORDINATE == B.MAX_COORDINATE == 1e4
    assert scenario.MAX_YAW_DEG == B.MAX_YAW_DEG == 360.0 and B.MAX_YAW == 2 * math.pi
    assert scenario.CONTROL_PERIOD_RANGE == B.CONTROL_PERIOD_RANGE == (0.001, 0.05)
    assert scenario.SINGLE_SUPPORT_RANGE == B.SINGLE_SUPPORT_RANGE
    assert (scenario.MAX_PHASE, scenario.MAX_WALK, scenario.MAX_FOOTSTEPS) == (B.MAX_PHASE, B.MAX_WALK, B.MAX_FOOTSTEPS)
    assert scenario.STEP_HEIGHT_RANGE == B.STEP_HEIGHT_RANGE
    assert scenario.GENERATOR_RANGES["damping"] == (0.0, B.MAX_DAMPING)
    assert (robot_config.MAX_RADIUS, robot_config.MAX_JOINT_SPEED) == (B.MAX_RADIUS, B.MAX_JOINT_SPEED)


@pytest.fixture(scope="module")
def robot():
    return load_robot_config("hrp2like")[0]


def _generator(robot, settings=None):
    return lm.PatternGenerator(robot, settings or lm.GeneratorSettings(), start_left=lm.Pose2(x=0.0, y=0.095),
                               start_right=lm.Pose2(x=0.0, y=-0.095))


@pytest.mark.parametrize("period", [1e-6, 0.0009, 0.051, math.nan, math.inf])
def test_control_period_outside_its_bounds_is_a_value_error(robot, period):
    with pytest.raises(ValueError, match=r"^control_period: must be between 0\.001 and 0\.05 s"):
        lm.GeneratorSettings(control_period=period)
    s = lm.GeneratorSettings()
    s.control_period = period  # set after construction: refused when the generator is built
    with pytest.raises(ValueError, match=r"^control_period: "):
        _generator(robot, s)


def test_generator_settings_take_the_scenario_bounds():
    for kw, field in [(dict(damping=1e3), "damping"), (dict(interaction_distance=1e308), "interaction_distance"),
                      (dict(safety_distance=0.6, interaction_distance=1.0), "safety_distance"),
                      (dict(foot_margin=1e308), "foot_margin"), (dict(com_feedback=3.0), "com_feedback")]:
        with pytest.raises(ValueError, match=f"^{field}: "):
            lm.GeneratorSettings(**kw)
    assert lm.GeneratorSettings(control_period=0.001).control_period == 0.001


BAD_POSES = [dict(x=1e308), dict(x=-1e155), dict(y=1e4 + 1), dict(x=math.nan), dict(y=math.inf),
             dict(yaw=math.radians(361.0)), dict(yaw=-math.inf)]


@pytest.mark.parametrize("bad", BAD_POSES, ids=lambda d: ",".join(f"{k}={v:g}" for k, v in d.items()))
def test_footsteps_beyond_the_bounds_are_value_errors(robot, bad):
    (key,) = bad
    pose = lm.Pose2(**bad)
    with pytest.raises(ValueError, match=rf"^pose\.{key}: must be"):
        lm.Footstep(side=lm.Side.Right, pose=pose)
    f = lm.Footstep(side=lm.Side.Right)
    f.pose = pose  # an attribute set later: refused where the footstep is used
    with pytest.raises(ValueError, match=rf"^pose\.{key}: "):
        f.validate()
    gen = _generator(robot)
    with pytest.raises(ValueError, match=rf"^footsteps\[0\]\.{key}: "):
        gen.add_footstep(f)
    gen.add_footstep(lm.Footstep(side=lm.Side.Right, pose=lm.Pose2(x=0.1, y=-0.095)))
    with pytest.raises(ValueError, match=rf"^footsteps\[0\]\.{key}: "):
        gen.change_footstep(0, pose)
    assert gen.footprints()[0].given.x == 0.1  # left as it was
    plan = lm.FootstepPlan(lm.Pose2(y=0.095), lm.Pose2(y=-0.095), 1.0, 1.0, 0.005)
    with pytest.raises(ValueError, match=rf"^footsteps\[0\]\.{key}: "):
        plan.push_back(f)
    with pytest.raises(ValueError, match=rf"^start\.left\.{key}: "):
        lm.FootstepPlan(pose, lm.Pose2(y=-0.095), 1.0, 1.0, 0.005)


def test_footstep_timing_and_height_beyond_the_bounds_are_value_errors():
    with pytest.raises(ValueError, match=r"^single_support: must be at most 60 s"):
        lm.Footstep(single_support=1e6)
    with pytest.raises(ValueError, match=r"^step_height: "):
        lm.Footstep(step_height=0.5)
    with pytest.raises(ValueError, match=r"^double_support: "):
        lm.Footstep(double_support=-1.0)
    lm.Footstep(pose=lm.Pose2(x=1e4, y=-1e4, yaw=2 * math.pi), single_support=60.0).validate()  # the bounds hold


def test_robot_configs_beyond_the_loader_bounds_are_value_errors(robot):
    robot.validate()
    spheres = robot.collision_spheres
    spheres[0].radius = 1e308
    bad = load_robot_config("hrp2like")[0]
    bad.collision_spheres = spheres
    with pytest.raises(ValueError, match=r"^collision_spheres\[0\]\.radius: must be positive and at most 1 m"):
        bad.validate()
    bad = load_robot_config("hrp2like")[0]
    bad.joint_limits = {bad.joint_names()[3]: lm.JointLimitOverride(velocity=1e6)}
    with pytest.raises(ValueError, match=r"\.velocity: must be positive and at most 100 rad/s"):
        bad.validate()


def test_cog_settings_take_the_control_period_bounds():
    """The COG generator alone (its preview control) as the generator: a ValueError, not the
    Riccati iteration's RuntimeError."""
    with pytest.raises(ValueError, match=r"^control_period: must be between 0\.001 and 0\.05 s"):
        lm.PreviewControl(lm.CogSettings(control_period=1e-6))
    lm.PreviewControl(lm.CogSettings(control_period=0.001))
