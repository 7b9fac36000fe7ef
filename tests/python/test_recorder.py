"""Long walks are cheap (issue 11 item 6): ``legmotion run`` streams the trajectory to disk, so
its peak memory does not grow with the length of the walk. Two walks through the command line,
one four times as long as the other: the longer writes about four times the CSV, and its peak
resident memory (the child's ru_maxrss) grows by far less than the CSV does. The documented
maximum walk (4,096 footsteps) is measured on demand (``LEGMOTION_LONG=1``; last result in
docs/runs.md)."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
LEGMOTION = [sys.executable, "-m", "legmotion.cli"]
LONG = os.environ.get("LEGMOTION_LONG", "") not in ("", "0")


def walk(n, single_support=0.6, double_support=0.1):
    """A straight walk of ``n`` footsteps of 0.1 m on hrp2like (the last one closes the feet)."""
    lines = [f"name: long walk {n}", "robot: hrp2like", "control_period: 0.005",
             f"timing: {{single_support: {single_support}, double_support: {double_support}, "
             "step_height: 0.05}",
             "initial_double_support: 1.0", "final_double_support: 1.0",
             "start:", "  left:  {x: 0.0, y: 0.095}", "  right: {x: 0.0, y: -0.095}", "footsteps:"]
    for i in range(n):
        side, y = ("right", -0.095) if i % 2 == 0 else ("left", 0.095)
        x = 0.1 * (i + 1) if i < n - 1 else 0.1 * i
        lines.append(f"  - {{side: {side}, x: {x:.3f}, y: {y}}}")
    return "\n".join(lines) + "\n"


def run_measured(tmp_path, n, **timing):
    """Runs ``legmotion run`` on a walk of n footsteps: (exit status, peak RSS [bytes], CSV bytes)."""
    scenario = tmp_path / f"walk{n}.yaml"
    scenario.write_text(walk(n, **timing))
    out = tmp_path / f"run{n}"
    proc = subprocess.Popen(LEGMOTION + ["run", str(scenario), "--out", str(out), "--quiet",
                                         "--no-figures"], cwd=tmp_path)
    _, status, usage = os.wait4(proc.pid, 0)
    proc.returncode = os.waitstatus_to_exitcode(status)
    return proc.returncode, usage.ru_maxrss * 1024, (out / "trajectory.csv").stat().st_size


def test_peak_memory_does_not_grow_with_the_walk(tmp_path):
    code_a, rss_a, csv_a = run_measured(tmp_path, 6)
    code_b, rss_b, csv_b = run_measured(tmp_path, 24)
    assert code_a == 0 and code_b == 0
    assert csv_b > 3 * csv_a  # the longer walk writes about four times the rows
    # Holding the trajectory would cost at least its CSV size again in memory (Python floats
    # take more than their text); streaming costs a few bytes a row (running metrics).
    growth = rss_b - rss_a
    assert growth < 0.25 * (csv_b - csv_a), (rss_a, rss_b, csv_a, csv_b)


@pytest.mark.skipif(not LONG, reason="the documented maximum walk: LEGMOTION_LONG=1 (minutes)")
def test_the_longest_documented_walk_is_cheap(tmp_path):
    code, rss, csv = run_measured(tmp_path, 4096)
    print(f"4096 footsteps: exit {code}, peak RSS {rss / 1e6:.0f} MB, trajectory.csv {csv / 1e6:.0f} MB")
    assert code in (0, 1)
    assert rss <= 300e6
