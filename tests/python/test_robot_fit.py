"""`legmotion robot fit` and `robot check` on real robots (issue 15).

Sphere quality is checked over the real meshes of Unitree G1 and Talos (example-robot-data) with
surface samples drawn independently of the fit's own (another seed, 4 per 5 mm square); the
fitted configs are loaded by the project's loader and walk a short straight walk whose files
pass the walk invariants (and ../shared/tools/check_run.py when it is there).
"""
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("trimesh")

from legmotion.robot_check import MAX_PROTRUSION, check_robot, sphere_protrusions  # noqa: E402
from legmotion.robot_config import load_robot_config  # noqa: E402
from legmotion.robot_fit import FitSettings, fit_robot, write_fitted_config  # noqa: E402
from legmotion.robots.sole_fit import inside_distance  # noqa: E402
from legmotion.robots.sphere_fit import (QUALITY_INFLATION, QUALITY_VOLUME_RATIO, Footprint, Sphere,  # noqa: E402
                                         sphere_quality, surface_samples)
from legmotion.robots.urdf_geometry import link_mesh, load_urdf_tree  # noqa: E402
from legmotion.run import run_scenario  # noqa: E402
from legmotion.scenario import load_scenario  # noqa: E402

import sysconfig  # noqa: E402

ERD = Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share" / "example-robot-data" / "robots"
G1 = ERD / "g1_description" / "urdf" / "g1_29dof_rev_1_0.urdf"
TALOS = ERD / "talos_data" / "robots" / "talos_reduced.urdf"
REPO = Path(__file__).resolve().parents[2]
CHECK_RUN = (REPO / ".." / "shared" / "tools" / "check_run.py").resolve()

pytestmark = pytest.mark.skipif(not G1.is_file(), reason="example-robot-data is not installed")


@pytest.fixture(scope="module")
def fits(tmp_path_factory):
    root = tmp_path_factory.mktemp("fit")
    out = {}
    for name, urdf in (("g1", G1), ("talos", TALOS)):
        res = fit_robot(str(urdf), FitSettings(name=f"{name}_fit"), out_dir=str(root / name))
        path = write_fitted_config(res, str(root / name / "config.yaml"))
        out[name] = (res, path)
    return out


def _spheres_of(config, link):
    return [Sphere(np.asarray(s["center"], dtype=float), float(s["radius"]))
            for s in config["collision_spheres"] if s["link"] == link]


def test_legs_found_by_role_whatever_the_chain_order(fits):
    g1 = fits["g1"][0].config["legs"]
    # G1's hip is pitch-roll-yaw from the pelvis down; the roles come from the joint axes
    assert g1["left"]["joints"] == {
        "hip_yaw": "left_hip_yaw_joint", "hip_roll": "left_hip_roll_joint", "hip_pitch": "left_hip_pitch_joint",
        "knee": "left_knee_joint", "ankle_pitch": "left_ankle_pitch_joint", "ankle_roll": "left_ankle_roll_joint"}
    talos = fits["talos"][0].config["legs"]
    assert [talos["right"]["joints"][r] for r in ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch",
                                                  "ankle_roll")] == [f"leg_right_{k}_joint" for k in range(1, 7)]
    # Talos has sole links within a few mm of the fitted frame: they are used as they are
    assert talos["right"]["sole_frame"] == "right_sole_link" and "sole_offset" not in talos["right"]
    # G1 has none: a frame is added on the ankle-roll link at its lowest flat face (3.5 cm below)
    off = g1["right"]["sole_offset"]
    assert off["parent"] == "right_ankle_roll_link"
    assert off["xyz"][2] == pytest.approx(-0.0355, abs=5e-4)
    every = {n for s in ("left", "right") for n in g1[s]["joints"].values()}
    assert len(every) == 12
    assert len(fits["g1"][0].config["locked_joints"]) == 17 and not every & set(fits["g1"][0].config["locked_joints"])


def test_sole_polygons_are_the_lowest_face_of_the_foot_not_the_contact_points(fits):
    res = fits["g1"][0]
    for side in ("left", "right"):
        P = np.asarray(res.config["sole_polygon"][side])
        # the G1 foot mesh: 0.207 m long (x -0.066..0.142), 0.075 m wide; the URDF's contact
        # spheres span only x -0.05..0.12, y +-0.03
        assert P[:, 0].min() < -0.06 and P[:, 0].max() > 0.135
        assert np.ptp(P[:, 1]) > 0.07
        assert 3 <= len(P) <= 12
        area2 = np.sum(P[:, 0] * np.roll(P[:, 1], -1) - P[:, 1] * np.roll(P[:, 0], -1))
        assert area2 > 0  # counter-clockwise
    # mirror images of each other (the two feet are separate meshes)
    L = np.asarray(res.config["sole_polygon"]["left"])
    R = np.asarray(res.config["sole_polygon"]["right"])
    assert np.ptp(L[:, 1]) == pytest.approx(np.ptp(R[:, 1]), abs=2e-3)


@pytest.mark.parametrize("robot", ["g1", "talos"])
def test_sphere_quality_over_the_real_meshes(fits, robot):
    """Issue 15 item 2, over the real meshes with samples the fit did not see (another seed, 4 per
    5 mm square, plus the mesh vertices): at most 4 spheres per link; union volume at most 2x the
    link's convex hull; every sample inside the spheres inflated by 10 mm on every shank and on
    G1's feet; foot spheres inside their soles seen from above, the uncovered fraction at the sole
    edges reported. Talos' feet cannot be held within 10 mm by 4 spheres that stay inside the sole
    (a sphere whose disc stays inside a right-angled sole corner is (sqrt 2 - 1) r from it, so each
    of the 4 corners of Talos' rectangular sole needs its own sphere of r <= 24 mm, and the sole's
    middle is then 7 cm from every sphere): the fit says so in its warnings, asserted here."""
    res, _ = fits[robot]
    tree = load_urdf_tree(res.urdf_path)
    for key, q in res.report["spheres"].items():
        link = q["link"]
        mesh = link_mesh(tree, link).mesh
        S = _spheres_of(res.config, link)
        assert 1 <= len(S) <= 4
        P = surface_samples(mesh, 0.005, seed=7)  # not the fit's samples
        fp = None
        if key.endswith("foot"):
            side = key.split("_")[0]
            T = np.eye(4)
            off = res.config["legs"][side].get("sole_offset")
            if off is not None:
                from legmotion.robots.urdf_geometry import transform

                T = transform(off["xyz"], off["rpy"])
            else:
                T = dict(tree.rigid_group(link))[res.config["legs"][side]["sole_frame"]]
            fp = Footprint(T, res.config["sole_polygon"][side])
        m = sphere_quality(P, S, float(mesh.convex_hull.volume), footprint=fp)
        assert m["volume_ratio"] <= QUALITY_VOLUME_RATIO, (key, m["volume_ratio"])
        if robot == "talos" and key.endswith("foot"):
            assert m["coverage_error"] > QUALITY_INFLATION
            assert any(key in w and "inside the sole" in w for w in res.warnings), res.warnings
        else:
            assert m["coverage_error"] <= QUALITY_INFLATION, (key, m["coverage_error"])
        if fp is not None:
            assert m["protrusion"] <= 1e-4, key
            assert 0.0 <= m["sole_edge_uncovered"] <= 1.0 and m["sole_edge_samples"] > 100
            assert q["sole_edge_uncovered"] == pytest.approx(m["sole_edge_uncovered"], abs=0.1)  # reported
    # in the half-sitting stance every left-right pair keeps d_s + 1 cm, measured on the loaded config
    config, info = load_robot_config(fits[robot][1])
    from legmotion.robot_check import check_robot

    chk = check_robot(fits[robot][1], str(Path(fits[robot][1]).parent / "check"), walks=False, draw=False)
    facts = chk.facts
    assert facts["stance_min_sphere_distance"] >= 0.03 + 0.01
    # robot check reports the same: the uncovered fraction at the sole edges of each foot, and a
    # warning for a link beyond the 10 mm bound (Talos' feet only)
    feet = {res.report["spheres"][f"{s}_foot"]["link"] for s in ("left", "right")}
    assert all(0.0 <= facts["coverage"][f]["sole_edge_uncovered"] <= 1.0 for f in feet)
    beyond = {w.split()[3] for w in chk.warnings if "outside them (robot fit's bound" in w}
    assert beyond == (feet if robot == "talos" else set()), chk.warnings
    hs = res.report["half_sitting"]
    if robot == "talos":  # its knee meshes are 2.8 cm apart in the legs-down stance: widened
        assert hs["leg_mesh_gap_hip_roll_0"] < 0.03 and hs["hip_roll_out_deg"] > 0
        assert hs["leg_mesh_gap"] >= 0.03 + 0.01 + 0.02
    else:
        assert hs["hip_roll_out_deg"] == 0.0


def test_half_sitting_is_flat_at_the_asked_height_and_keeps_the_legs_apart(tmp_path):
    res = fit_robot(str(G1), FitSettings(waist_height=0.70, spheres_per_link=2, name="g1_low"),
                    out_dir=str(tmp_path))
    path = write_fitted_config(res, str(tmp_path / "g1_low.yaml"))
    config, info = load_robot_config(path)
    from legmotion.robot_check import _Model

    m = _Model(config, info)
    m.fk(m.half_sitting)
    for side in ("left", "right"):
        T = m.frame(info["sole_frames"][side])
        assert T[2, 3] == pytest.approx(-0.70, abs=1e-6)  # the root link 0.70 m above the sole
        assert T[2, 2] == pytest.approx(1.0, abs=1e-8)  # the sole is flat
    hs = res.report["half_sitting"]
    assert 40.0 < hs["left_knee_deg"] < 90.0
    assert hs["stance_min_sphere_distance"] >= 0.03 + 0.01
    assert all(q["spheres"] <= 2 for q in res.report["spheres"].values())


@pytest.mark.parametrize("robot", ["g1", "talos"])
def test_fitted_config_walks_straight_unedited(fits, robot, tmp_path):
    _, path = fits[robot]
    config, info = load_robot_config(path)
    stance = 0.12 if robot == "g1" else 0.085
    text = (f"name: fitted {robot} straight\nrobot: \"{path}\"\n"
            "timing: {single_support: 0.8, double_support: 0.1, step_height: 0.05}\n"
            "initial_double_support: 0.8\nfinal_double_support: 0.8\nfootsteps:\n"
            f"  - {{side: right, x: 0.12, y: {-stance}}}\n  - {{side: left, x: 0.24, y: {stance}}}\n"
            f"  - {{side: right, x: 0.24, y: {-stance}}}\n")
    # the stance width of the fitted half-sitting
    from legmotion.robot_check import _stance_y

    st = _stance_y(config, info)
    text = text.replace(f"{-stance}", str(st["right"])).replace(f"{stance}", str(st["left"]))
    scen = tmp_path / "straight.yaml"
    scen.write_text(text)
    res = run_scenario(load_scenario(str(scen)), str(tmp_path / "run"), progress=False, figures=False)
    assert res.success, res.failure
    assert res.report["metrics"]["min_distance"] >= 0.03 - 1e-3
    if CHECK_RUN.is_file():
        p = subprocess.run([sys.executable, str(CHECK_RUN), str(tmp_path / "run"), "--scenario", str(scen)],
                           capture_output=True, text=True)
        assert p.returncode == 0, p.stdout + p.stderr


def test_check_catches_spheres_sticking_out_of_the_sole(fits, tmp_path):
    _, path = fits["g1"]
    text = Path(path).read_text()
    config, info = load_robot_config(path)
    assert max(p["protrusion"] for p in sphere_protrusions(config, info)) <= 1e-4
    ok = check_robot(path, str(tmp_path / "ok"), walks=False, draw=False)
    assert not any("sticks out" in f for f in ok.failures), ok.failures
    # widen one foot sphere by 2 cm: it now reaches 2 cm beyond the sole's outline
    lines = text.splitlines()
    k = next(i for i, l in enumerate(lines) if "name: l_foot_0," in l)
    r = float(lines[k].split("radius: ")[1].rstrip("}"))
    lines[k] = lines[k].replace(f"radius: {lines[k].split('radius: ')[1]}", f"radius: {r + 0.02:.4f}}}")
    bad = tmp_path / "bad.yaml"
    bad.write_text("\n".join(lines) + "\n")
    res = check_robot(str(bad), str(tmp_path / "bad"), walks=False, draw=True)
    assert not res.passed
    assert any("l_foot_0 sticks out of the left sole" in f for f in res.failures), res.failures
    assert (tmp_path / "bad" / "robot.png").is_file()
    assert max(p["protrusion"] for p in res.facts["protrusions"]) > MAX_PROTRUSION


def test_cli_refuses_bad_arguments(tmp_path):
    from legmotion.cli import main

    assert main(["robot", "fit", str(G1), "--out", str(tmp_path / "c.yaml"), "--spheres-per-link", "5"]) == 2
    assert main(["robot", "fit", str(tmp_path / "missing.urdf"), "--out", str(tmp_path / "c.yaml")]) == 2
    assert main(["robot", "check", str(tmp_path / "missing.yaml"), "--no-walks"]) == 2
    assert not (tmp_path / "c.yaml").exists()


def test_shipped_g1_is_the_fit_plus_its_documented_hand_edits(fits):
    """models/g1/config.yaml is `robot fit` output plus the two edits models/g1/README.md lists
    (shoulder rolls 0.2 rad out, 10 rad/s leg joint velocity cap): everything else is the fit's."""
    import yaml

    shipped = yaml.safe_load((REPO / "models" / "g1" / "config.yaml").read_text())
    fitted = fits["g1"][0].config
    for key in ("root_link", "legs", "sole_polygon", "half_sitting_deg", "collision_pairs"):
        assert shipped[key] == fitted[key], key
    # the sphere fit's SLSQP runs take slightly different paths with a multi-threaded BLAS: the
    # same spheres to 2 mm
    assert [(s["name"], s["link"]) for s in shipped["collision_spheres"]] == \
        [(s["name"], s["link"]) for s in fitted["collision_spheres"]]
    for a, b in zip(shipped["collision_spheres"], fitted["collision_spheres"]):
        assert np.allclose(a["center"], b["center"], atol=0.002) and abs(a["radius"] - b["radius"]) <= 0.002, (a, b)
    edits = {k: (shipped["locked_joints"][k], v) for k, v in fitted["locked_joints"].items()
             if shipped["locked_joints"][k] != v}
    assert edits == {"left_shoulder_roll_joint": (0.2, 0.0), "right_shoulder_roll_joint": (-0.2, 0.0)}
    assert set(shipped) - set(fitted) == {"joint_limits"}
    assert all(v == {"velocity": 10.0} for v in shipped["joint_limits"].values()) and len(shipped["joint_limits"]) == 12
