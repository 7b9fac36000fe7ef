"""The C++ package: `cmake --install` of the core, then a separate project that uses
find_package(legmotion) and walks (examples/cpp). Slow (it compiles the core once more),
so it builds into build/cxx-package and reuses it when nothing changed."""
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
BUILD = REPO / "build" / "cxx-package"

pytestmark = pytest.mark.skipif(shutil.which("cmake") is None or shutil.which("g++") is None,
                                reason="needs cmake and g++")


def run(args, **kw):
    proc = subprocess.run([str(a) for a in args], capture_output=True, text=True, **kw)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


def test_find_package_and_walk():
    cmeel = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix"
    prefix = BUILD / "install"
    env = dict(os.environ, CMAKE_BUILD_PARALLEL_LEVEL=str(os.cpu_count() or 2))
    common = [f"-DCMAKE_PREFIX_PATH={cmeel}", f"-DPython_EXECUTABLE={sys.executable}", "-DCMAKE_BUILD_TYPE=Release"]
    run(["cmake", "-S", REPO, "-B", BUILD / "core", "-DLEGMOTION_BUILD_PYTHON=OFF",
         f"-DCMAKE_INSTALL_PREFIX={prefix}", *common], env=env)
    run(["cmake", "--build", BUILD / "core"], env=env)
    run(["cmake", "--install", BUILD / "core"], env=env)
    assert (prefix / "lib" / "cmake" / "legmotion" / "legmotionConfig.cmake").is_file()
    assert (prefix / "include" / "legmotion" / "pattern_generator.hpp").is_file()
    run(["cmake", "-S", REPO / "examples" / "cpp", "-B", BUILD / "consumer",
         f"-DCMAKE_PREFIX_PATH={prefix};{cmeel}", *common[1:]], env=env)
    run(["cmake", "--build", BUILD / "consumer"], env=env)
    out = run([BUILD / "consumer" / "walk", REPO / "models"], env=env).stdout
    assert "walk completed: 4 steps" in out
    assert out.count("landed step") == 4
