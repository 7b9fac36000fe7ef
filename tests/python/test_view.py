"""The 3-D replay page (legmotion view) in a real browser: headless Chromium opens view.html from
disk with the network off; the scene drawn at a slider time equals trajectory.csv's row there."""
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
from importlib import resources

import numpy as np
import pytest

from legmotion.run import run_scenario
from legmotion.scenario import load_scenario
from legmotion.view import VIEW_FILE, GhostTrajectory, write_view

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CHROMIUM = "/usr/bin/chromium"
# Debian's chromium, flags of shared/BUILDING.md; never `playwright install` (no downloads here).
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]
POSE = ("x", "y", "z", "qx", "qy", "qz", "qw")
MAX_BYTES = 25e6


def rotation(q):
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def transform(row, prefix):
    p = np.array([float(row[f"{prefix}_{s}"]) for s in POSE])
    T = np.eye(4)
    T[0:3, 0:3] = rotation(p[3:7] / np.linalg.norm(p[3:7]))
    T[0:3, 3] = p[0:3]
    return T


def embedded_data(html):
    m = re.search(r'<script type="application/json" id="legmotion-data">(.*?)</script>', html, re.S)
    return json.loads(m.group(1).replace("<\\/", "</"))


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """The paper's cross-legged walking (Fig. 5), written with its replay."""
    out = str(tmp_path_factory.mktemp("view") / "cross_legged")
    result = run_scenario(load_scenario(os.path.join(ROOT, "scenarios", "cross_legged.yaml")), out,
                          progress=False, figures=False)
    assert result.success, result.failure
    view = write_view(out)
    assert view.path == os.path.join(out, VIEW_FILE) and os.path.getsize(view.path) == view.bytes
    assert view.bytes < MAX_BYTES and view.ghost is False
    return out


@pytest.fixture(scope="module")
def rows(run_dir):
    with open(os.path.join(run_dir, "trajectory.csv"), newline="") as f:
        return list(csv.DictReader(f))


@pytest.fixture(scope="module")
def browser():
    sync_api = pytest.importorskip("playwright.sync_api")
    assert os.access(CHROMIUM, os.X_OK), "scripts/setup installs Debian's chromium"
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield b
        b.close()


class Page:
    """One view.html opened from disk, offline, with everything it logs and requests."""

    def __init__(self, browser, path):
        self.context = browser.new_context(offline=True, viewport={"width": 1280, "height": 720})
        self.page = self.context.new_page()
        self.console, self.errors, self.requests = [], [], []
        self.page.on("console", lambda m: self.console.append((m.type, m.text)))
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.url = "file://" + os.path.abspath(path)
        self.page.goto(self.url)
        self.page.wait_for_function("window.legmotionView && window.legmotionView.ready",
                                    timeout=60000)

    def js(self, expr, arg=None):
        return self.page.evaluate(expr, arg)

    def rendered(self):
        self.js("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")

    def close(self):
        self.context.close()


@pytest.fixture(scope="module")
def page(browser, run_dir):
    p = Page(browser, os.path.join(run_dir, VIEW_FILE))
    yield p
    p.close()


def test_page_opens_offline_plays_and_logs_no_error(page):
    page.page.wait_for_function("legmotionView.time() > legmotionView.t0", timeout=30000)
    assert page.js("legmotionView.playing()")
    assert page.errors == []
    assert [m for m in page.console if m[0] == "error"] == []
    # Nothing but the file itself was asked for: no server, no network.
    assert page.requests == [page.url]


def swing_test_times(rows, frame_times):
    """Two frame times in mid single support of two different steps, swing sole > 0.3 m/s."""
    t = np.array([float(r["t"]) for r in rows])
    picks = {}
    for ft in frame_times:
        i = int(np.argmin(np.abs(t - ft)))
        r = rows[i]
        if r["phase"] != "single" or not 0 < i < len(rows) - 1:
            continue
        step = int(r["step"])
        same = [k for k, x in enumerate(rows) if x["phase"] == "single" and int(x["step"]) == step]
        if not same[0] + len(same) / 3 <= i <= same[0] + 2 * len(same) / 3:
            continue  # mid single support: its middle third
        swing = "rsole" if r["support"] == "left" else "lsole"
        v = np.linalg.norm([float(rows[i + 1][f"{swing}_{a}"]) - float(rows[i - 1][f"{swing}_{a}"])
                            for a in "xyz"]) / (t[i + 1] - t[i - 1])
        if v > 0.3 and v > picks.get(step, (0, 0, 0, 0))[3]:
            picks[step] = (ft, i, swing, v)
    assert len(picks) >= 2, "the walk has two steps with a fast swing in mid single support"
    steps = sorted(picks)
    return [picks[steps[0]], picks[steps[len(steps) // 2]]]


def test_scene_at_slider_times_equals_the_trajectory(page, rows):
    page.js("legmotionView.pause()")
    frames = page.js("legmotionView.frameTimes")
    assert len(frames) >= 45 * float(rows[-1]["t"])  # ~50 Hz
    for ft, i, swing, speed in swing_test_times(rows, frames):
        page.js("t => legmotionView.seek(t)", ft)
        page.rendered()
        scene_t, cursor_t, slider_t = page.js(
            "[legmotionView.sceneTime(), legmotionView.cursorTime(), legmotionView.sliderTime()]")
        assert abs(scene_t - ft) < 1e-6 and cursor_t == pytest.approx(scene_t, abs=1e-9)
        assert slider_t == pytest.approx(ft, abs=1e-9)
        for name, prefix in (("waist", "waist"), (swing, swing)):
            drawn = np.array(page.js("n => legmotionView.pose(n)", name))
            want = transform(rows[i], prefix)
            assert np.max(np.abs(drawn[0:3, 3] - want[0:3, 3])) < 1e-3, (name, ft)
            assert np.max(np.abs(drawn[0:3, 0:3] - want[0:3, 0:3])) < 1e-3, (name, ft)


def test_screenshot_shows_the_robot(page, tmp_path):
    from PIL import Image, ImageChops

    page.js("legmotionView.pause(); legmotionView.seek(legmotionView.t0 + 2.4)")
    scene = page.page.locator("#meshcat-pane")
    page.rendered()
    with_robot = tmp_path / "with.png"
    scene.screenshot(path=str(with_robot))
    for layer in ("robot", "spheres", "footprints", "traces"):
        page.js(f"legmotionView.show('{layer}', false)")
    page.rendered()
    without = tmp_path / "without.png"
    scene.screenshot(path=str(without))
    page.js("['robot', 'spheres', 'footprints', 'traces'].forEach(l => legmotionView.show(l, true))")
    a, b = Image.open(with_robot).convert("RGB"), Image.open(without).convert("RGB")
    diff = np.asarray(ImageChops.difference(a, b)).max(axis=2)
    # Robot, spheres and footprints cover thousands of pixels of a 1280 x 720 page.
    assert int(np.count_nonzero(diff > 24)) > 5000


def test_spheres_recomputed_with_pinocchio_match_the_run(run_dir):
    with open(os.path.join(run_dir, VIEW_FILE), encoding="utf-8") as f:
        data = embedded_data(f.read())
    d_run = np.array(data["min_distance"], dtype=float)
    d_view = np.array(data["sphere_min_distance"], dtype=float)
    assert np.max(np.abs(d_run - d_view)) < 1e-3
    dist = np.array(data["spheres"]["distance"], dtype=float)
    assert dist.shape == (len(data["t"]), 10)
    assert np.allclose(np.nanmin(dist, axis=1), d_view, atol=1e-4)
    assert data["safety_distance"] == 0.03
    assert data["footprints"] and any(fp["modified_by"] for fp in data["footprints"])


def test_closed_loop_columns_give_a_ghost(browser, run_dir, rows, tmp_path):
    """gt_* columns (closed-loop runs) are drawn as the simulated robot; here they are the
    commanded waist shifted 0.2 m sideways."""
    sim_dir = tmp_path / "closed_loop"
    shutil.copytree(run_dir, sim_dir)
    os.remove(sim_dir / VIEW_FILE)
    head = list(rows[0].keys())
    extra = [f"gt_waist_{s}" for s in POSE] + ["gt_zmp_x", "gt_zmp_y"]
    with open(sim_dir / "trajectory.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(head + extra)
        for r in rows:
            gt = [float(r[f"waist_{s}"]) + (0.2 if s == "y" else 0.0) for s in POSE]
            w.writerow([r[k] for k in head] + [repr(v) for v in gt] + [r["zmp_x"], r["zmp_y"]])
    view = write_view(str(sim_dir))
    assert view.ghost and view.bytes < MAX_BYTES
    p = Page(browser, view.path)
    try:
        assert p.js("document.getElementById('lm-ghost-toggle').hidden") is False
        frames = p.js("legmotionView.frameTimes")
        ft = frames[len(frames) // 2]
        p.js("t => { legmotionView.pause(); legmotionView.seek(t); }", ft)
        i = int(np.argmin([abs(float(r["t"]) - ft) for r in rows]))
        ghost = np.array(p.js("legmotionView.pose('ghost_waist')"))
        waist = np.array(p.js("legmotionView.pose('waist')"))
        assert np.max(np.abs(ghost[0:3, 3] - (transform(rows[i], "waist")[0:3, 3]
                                              + [0, 0.2, 0]))) < 1e-3
        assert np.max(np.abs(waist[0:3, 3] - transform(rows[i], "waist")[0:3, 3])) < 1e-3
        assert p.errors == [] and [m for m in p.console if m[0] == "error"] == []
    finally:
        p.close()


def test_ghost_without_joint_angles_uses_the_commanded_ones(run_dir, rows, tmp_path):
    t = np.array([float(r["t"]) for r in rows])
    waist = np.array([[float(r[f"waist_{s}"]) for s in POSE] for r in rows])
    out = tmp_path / "ghost.html"
    view = write_view(run_dir, ghost=GhostTrajectory(t=t[::3], waist=waist[::3]), out=str(out))
    assert view.ghost and os.path.isfile(out)
    with open(out, encoding="utf-8") as f:
        data = embedded_data(f.read())
    assert data["ghost"]["label"] and data["ghost"]["zmp_x"] is None


def test_cli_view_writes_the_page_and_refuses_a_folder_without_a_run(run_dir, tmp_path):
    out = tmp_path / "page.html"
    done = subprocess.run([sys.executable, "-m", "legmotion.cli", "view", run_dir, "--out",
                           str(out)], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert os.path.getsize(out) > 0 and "replay written to" in done.stderr
    bad = subprocess.run([sys.executable, "-m", "legmotion.cli", "view", str(tmp_path)],
                         capture_output=True, text=True, timeout=300)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1
    assert "RUN_DIR" in bad.stderr


def test_page_script_ships_with_the_package():
    assets = resources.files("legmotion") / "view_assets"
    for name in ("view.html", "view.js", "view.css"):
        assert (assets / name).is_file(), name


TWO_STEPS = """\
name: two steps
robot: hrp2like
initial_double_support: 0.3
final_double_support: 0.3
timing: {single_support: 0.6, double_support: 0.1}
footsteps:
  - {side: right, x: 0.15, y: -0.095}
  - {side: left, x: 0.15, y: 0.095}
"""


def cli(*args):
    return subprocess.run([sys.executable, "-m", "legmotion.cli", *map(str, args)],
                          capture_output=True, text=True, timeout=300).returncode


def test_run_and_simulate_with_view_flag(tmp_path):
    scenario = tmp_path / "two_steps.yaml"
    scenario.write_text(TWO_STEPS)
    out = tmp_path / "run"
    assert cli("run", scenario, "--out", out, "--no-figures", "-q", "--view") == 0
    with open(out / VIEW_FILE, encoding="utf-8") as f:
        assert embedded_data(f.read())["ghost"] is None
    pytest.importorskip("mujoco")
    assert cli("simulate", out, "--duration", "0.5", "--view") == 0
    with open(out / VIEW_FILE, encoding="utf-8") as f:
        data = embedded_data(f.read())
    ghost = data["ghost"]
    assert "open loop" in ghost["label"]
    zx = np.array(ghost["zmp_x"], dtype=float)
    t = np.array(data["t"])
    assert np.isfinite(zx[t < 0.45]).all() and np.isnan(zx[t > 0.55]).all()
