"""The wheel, installed alone into a fresh virtual environment: the core runs, and every optional
part that is missing says in one line which extra brings it (never a traceback)."""
import os
import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _run(cmd, **kw):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, timeout=900, **kw)


@pytest.fixture(scope="module")
def fresh_env(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("wheel")
    # The same build folder and options as scripts/setup: an incremental build, not a new one.
    env = dict(os.environ, LEGMOTION_BUILD_TESTS="ON", LEGMOTION_BUILD_BENCH="ON",
               CMAKE_BUILD_PARALLEL_LEVEL=os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL", "2"))
    built = _run([sys.executable, "-m", "pip", "wheel", "-q", "--no-build-isolation", "--no-deps",
                  "-w", tmp / "dist", ROOT], cwd=ROOT, env=env)
    assert built.returncode == 0, built.stderr[-3000:]
    wheels = list((tmp / "dist").glob("legmotion-*.whl"))
    assert len(wheels) == 1
    venv.create(tmp / "venv", with_pip=True)
    py = tmp / "venv" / "bin" / "python"
    inst = _run([py, "-m", "pip", "install", "-q", wheels[0]])
    assert inst.returncode == 0, inst.stderr[-3000:]
    return tmp, py


def test_the_wheel_alone_runs_a_walk_and_names_missing_extras(fresh_env):
    tmp, py = fresh_env
    exe = py.parent / "legmotion"
    # the core: a paper walk on the bundled robot (its models travel in the wheel)
    out = tmp / "straight"
    r = _run([exe, "run", ROOT / "scenarios" / "straight_walking.yaml", "--out", out, "--quiet"])
    assert r.returncode == 0, r.stderr
    assert (out / "report.json").is_file() and (out / "figures").is_dir()
    # no optional part is installed in this environment
    have = _run([py, "-c", "import importlib.util as u; print([m for m in ('mujoco', 'ray', 'pyarrow', "
                 "'meshcat') if u.find_spec(m)])"])
    assert have.stdout.strip() == "[]", have.stdout
    # a robot from example-robot-data: refused, naming the extra
    r = _run([exe, "run", ROOT / "scenarios" / "talos_straight_walking.yaml", "--out", tmp / "talos"])
    assert r.returncode == 2, (r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "legmotion[robots]" in lines[0] and "Traceback" not in r.stderr, r.stderr
    assert not (tmp / "talos").exists()
    # the physics replay: refused, naming the extra
    r = _run([exe, "simulate", out])
    assert r.returncode == 2, (r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "legmotion[sim]" in lines[0] and "Traceback" not in r.stderr, r.stderr


def test_the_wheel_ships_the_type_stubs(fresh_env):
    """The stubs of the extension (nanobind's stubgen) and py.typed are in the installed wheel."""
    tmp, py = fresh_env
    r = _run([py, "-c", "import legmotion, pathlib; p = pathlib.Path(legmotion.__file__).parent; "
                        "print((p / 'py.typed').is_file()); print((p / '_core.pyi').read_text())"], cwd=tmp)
    assert r.returncode == 0, r.stderr
    first, stub = r.stdout.split("\n", 1)
    assert first == "True"
    for name in ("class PatternGenerator:", "class GeneratorSettings:", "class Footstep:", "class CheckLimits:",
                 "def change_footstep(", "def __init__(self, *, side: Side = ..., pose: Pose2 = ..."):
        assert name in stub, name
