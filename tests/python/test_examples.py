"""The examples run, so they never rot."""
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def test_online_loop_example():
    proc = subprocess.run([sys.executable, str(REPO / "examples" / "online_loop.py"), "--steps", "5"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "moved footstep 2 mid-swing: Applied" in proc.stdout
    assert "walked 5 steps" in proc.stdout
    # The changed footstep was followed: its realized pose is the new request.
    line = [l for l in proc.stdout.splitlines() if l.strip().startswith("step 2")][0]
    assert "given (0.470, -0.120)" in line and "realized (0.470, -0.120)" in line


def test_readme_online_example_runs():
    """The README's Python snippet, executed as written (keyword constructors, repr)."""
    text = (REPO / "README.md").read_text()
    block = text.split("From Python, in a control loop", 1)[1].split("```python\n", 1)[1]
    code = block.split("```", 1)[0]
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120, cwd=REPO)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.startswith("RealizedFootstep(step=1, side=Side.Left, given=Pose2(x=0.45")
