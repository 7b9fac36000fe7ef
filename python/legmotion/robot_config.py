"""Robot configuration files: which URDF joints form the legs, the soles, the collision spheres.

The format is documented key by key in ``docs/robot-config.md`` (and step by step in
``docs/robots.md``). In short (``models/<name>/config.yaml`` for the bundled robots)::

    name: hrp2like
    urdf: hrp2like.urdf                 # relative to this file, absolute, or cmeel://<share path>
    root_link: WAIST_LINK
    legs:
      right:
        joints: {hip_yaw: J, hip_roll: J, hip_pitch: J, knee: J, ankle_pitch: J, ankle_roll: J}
        sole_frame: r_sole              # a frame of the URDF, or a new one with sole_offset:
        sole_offset: {parent: RLEG_LINK5, xyz: [0, 0, -0.105], rpy: [0, 0, 0]}
      left: {...}
    locked_joints: {JOINT: value_rad}   # non-leg joints held fixed (others at zero)
    sole_polygon: [[x, y], ...]         # both feet; or {left: [...], right: [...] | mirror}
    zmp_point: sole_centre              # or sole_frame, or {left: [x, y], right: [x, y] | mirror}
    joint_limits: {JOINT: {lower: rad, upper: rad, velocity: rad/s}}   # overrides of the URDF
    half_sitting_deg: {JOINT: deg}      # the 12 leg joints
    collision_spheres:
      - {name: r_shank_0, link: RLEG_LINK3, center: [0, 0, -0.05], radius: 0.055}
    collision_pairs: left_vs_right      # or a list of [sphere_a, sphere_b]

Errors name the offending field: ``RobotConfigError("collision_spheres[2].radius: must be positive")``.

The robot the generator uses is the URDF plus the config's sole frames and limit overrides;
:func:`write_robot_urdf` writes exactly that robot as a URDF, so that the checker and every tool
(multi-body ZMP, figures, simulation) see the same robot. ``info["urdf"]`` is such a written copy
whenever the config edits the robot (else the URDF itself).
"""
from __future__ import annotations

import hashlib
import math
import os
import sysconfig
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

from legmotion import _core
from legmotion._core import bounds as _bounds

__all__ = ["RobotConfigError", "load_robot_config", "bundled_robots", "models_dir", "write_robot_urdf",
           "robot_urdf_text", "resolve_mesh_uri", "urdf_with_resolved_meshes", "LEG_ROLES",
           "polygon_intersection", "mirror_polygon"]

#: The six leg joints by role, in the order of the joint vector q (each leg).
LEG_ROLES = ("hip_yaw", "hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll")

_KEYS = {"name", "urdf", "root_link", "legs", "locked_joints", "sole_polygon", "half_sitting_deg",
         "collision_spheres", "collision_pairs", "description", "zmp_point", "joint_limits"}
_LEG_KEYS = ("joints", "sole_frame", "sole_offset")
_MAX_MESSAGE = 200


class RobotConfigError(ValueError):
    """A robot config is invalid; ``field`` names the offending entry."""

    def __init__(self, field: str, what: str, path: str | None = None):
        self.field = field
        self.what = what
        prefix = f"{path}: " if path else ""
        super().__init__(f"{prefix}{field}: {what}")


def _short(v) -> str:
    r = repr(v)
    return r if len(r) <= 60 else r[:57] + "..."


def models_dir() -> Path:
    """Folder of the bundled robot models (installed with the package, or the source tree)."""
    here = Path(__file__).resolve().parent
    for cand in (here / "models", here.parent.parent / "models"):
        if cand.is_dir():
            return cand
    raise FileNotFoundError("bundled models not found next to the legmotion package")


def bundled_robots() -> list[str]:
    return sorted(p.parent.name for p in models_dir().glob("*/config.yaml"))


def _cmeel_share() -> Path:
    return Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "share"


def _resolve_urdf(value: str, base: Path) -> str:
    if value.startswith("cmeel://"):
        path = _cmeel_share() / value[len("cmeel://"):]
        if not path.exists() and value.startswith("cmeel://example-robot-data/"):
            from legmotion.extras import require_distribution
            require_distribution("robots", "example-robot-data", f"the URDF {value}")
        return str(path)
    p = Path(os.path.expanduser(value))
    if not p.is_absolute():
        p = base / p
    return str(p.resolve())


# ---------------------------------------------------------------------------------------------
# Meshes: package:// URIs, cmeel paths, paths relative to the URDF


def _package_roots(urdf_dir: Path) -> List[Path]:
    roots = [Path(p) for p in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if p]
    roots.append(_cmeel_share())
    roots.append(_cmeel_share() / "example-robot-data" / "robots")
    # the folders above the URDF (a package's robots/ or urdf/ folder sits in the package)
    roots.extend(list(urdf_dir.parents)[:4])
    return roots


def resolve_mesh_uri(uri: str, urdf_dir: str | os.PathLike) -> str:
    """An absolute file path for a URDF mesh filename, or ``uri`` unchanged when none is found.

    ``package://PKG/rest`` is looked up as ``<root>/PKG/rest`` for the roots of
    ``ROS_PACKAGE_PATH``, the cmeel prefix's ``share`` (where example-robot-data installs its
    packages, ``share/example-robot-data/robots/talos_data/...``) and the folders above the URDF;
    ``cmeel://rest`` (as the config's ``urdf`` key) and an absolute path into another
    environment's ``cmeel.prefix/share/`` are looked up in this environment's cmeel share;
    ``file://`` and relative paths are taken relative to the URDF's folder.
    """
    base = Path(urdf_dir)
    if uri.startswith("cmeel://"):
        cand = _cmeel_share() / uri[len("cmeel://"):]
        return str(cand.resolve()) if cand.is_file() else uri
    marker = "cmeel.prefix/share/"
    if marker in uri and not Path(uri).is_file():  # an absolute path into another environment's cmeel prefix
        cand = _cmeel_share() / uri.split(marker, 1)[1]
        if cand.is_file():
            return str(cand.resolve())
    if uri.startswith("package://"):
        rest = uri[len("package://"):]
        for root in _package_roots(base):
            cand = root / rest
            if cand.is_file():
                return str(cand.resolve())
        return uri
    if uri.startswith("file://"):
        uri = uri[len("file://"):]
    p = Path(os.path.expanduser(uri))
    if not p.is_absolute():
        p = base / p
    return str(p.resolve()) if p.is_file() else uri


def _resolve_meshes(root: ET.Element, urdf_dir: Path) -> int:
    n = 0
    for mesh in root.iter("mesh"):
        fn = mesh.get("filename")
        if fn:
            new = resolve_mesh_uri(fn, urdf_dir)
            if new != fn:
                mesh.set("filename", new)
                n += 1
    return n


def _parse_urdf(path: str) -> ET.Element:
    try:
        return ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        raise RobotConfigError("urdf", f"cannot parse '{path}': {e}") from None


def _cache_write(text: str, stem: str) -> str:
    """Writes `text` to a content-addressed file in the temp folder (reused when it exists)."""
    h = hashlib.sha256(text.encode()).hexdigest()[:16]
    folder = Path(tempfile.gettempdir()) / f"legmotion-urdf-{os.getuid() if hasattr(os, 'getuid') else 0}"
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / f"{stem}-{h}.urdf"
    if not out.is_file():
        tmp = folder / f".{out.name}.{os.getpid()}"
        tmp.write_text(text)
        os.replace(tmp, out)
    return str(out)


def urdf_with_resolved_meshes(urdf: str) -> str:
    """The URDF itself if every mesh resolves as written, else a copy with absolute mesh paths."""
    root = _parse_urdf(urdf)
    if _resolve_meshes(root, Path(urdf).resolve().parent) == 0:
        return urdf
    return _cache_write(ET.tostring(root, encoding="unicode"), Path(urdf).stem + "-meshes")


# ---------------------------------------------------------------------------------------------
# The robot actually used, as a URDF


def _fmt(v: Sequence[float]) -> str:
    return " ".join(repr(float(x)) for x in v)


def robot_urdf_text(info: dict) -> str:
    """The URDF of the robot the generator uses (see :func:`write_robot_urdf`), as text."""
    src = info.get("source_urdf", info["urdf"])
    root = _parse_urdf(src)
    _resolve_meshes(root, Path(src).resolve().parent)
    links = {l.get("name") for l in root.findall("link")}
    joints = {j.get("name"): j for j in root.findall("joint")}
    for side in ("left", "right"):
        off = (info.get("sole_offsets") or {}).get(side)
        if not off:
            continue
        name = info["sole_frames"][side]
        jname = f"{name}_fixed_joint"
        while jname in joints:
            jname += "_"
        ET.SubElement(root, "link", {"name": name})
        j = ET.SubElement(root, "joint", {"name": jname, "type": "fixed"})
        ET.SubElement(j, "parent", {"link": off["parent"]})
        ET.SubElement(j, "child", {"link": name})
        ET.SubElement(j, "origin", {"xyz": _fmt(off["xyz"]), "rpy": _fmt(off["rpy"])})
        links.add(name)
        joints[jname] = j
    for jn, lim in (info.get("joint_limit_overrides") or {}).items():
        j = joints[jn]
        el = j.find("limit")
        if el is None:
            el = ET.SubElement(j, "limit", {"effort": "0"})
        for key in ("lower", "upper", "velocity"):
            if key in lim:
                el.set(key, repr(float(lim[key])))
    ET.indent(root)
    return '<?xml version="1.0"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def write_robot_urdf(info: dict, path: str | os.PathLike) -> str:
    """Writes the URDF of the robot actually used to ``path`` and returns its absolute path.

    It is the config's URDF with the config's sole frames added (a link per sole frame on a fixed
    joint to its parent link at the configured xyz/rpy), the joint limit overrides applied to the
    joints' ``<limit>`` and every mesh filename made absolute (``package://`` resolved), so that
    ``check_run.py``, the multi-body ZMP, the figures and the simulation see the robot whose
    limits the generator enforced. A run writes it beside its files and points ``report.json``'s
    ``urdf`` to it.
    """
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(robot_urdf_text(info))
    return str(p.resolve())


# ---------------------------------------------------------------------------------------------
# Polygons


def polygon_area2(poly: Sequence[Sequence[float]]) -> float:
    P = np.asarray(poly, dtype=float)
    return float(np.sum(P[:, 0] * np.roll(P[:, 1], -1) - P[:, 1] * np.roll(P[:, 0], -1)))


def mirror_polygon(poly: Sequence[Sequence[float]]) -> List[List[float]]:
    """The outline mirrored about the sole's x axis (y -> -y), still counter-clockwise."""
    return [[float(x), -float(y)] for x, y in reversed([tuple(v) for v in poly])]


def polygon_intersection(P: Sequence[Sequence[float]], Q: Sequence[Sequence[float]]) -> List[List[float]]:
    """Intersection of two convex counter-clockwise polygons (Sutherland-Hodgman), counter-clockwise."""
    out = [np.asarray(v, dtype=float) for v in P]
    Qa = [np.asarray(v, dtype=float) for v in Q]
    for i in range(len(Qa)):
        a, b = Qa[i], Qa[(i + 1) % len(Qa)]
        e = b - a

        def side(p):
            return e[0] * (p[1] - a[1]) - e[1] * (p[0] - a[0])

        inp, out = out, []
        for k in range(len(inp)):
            cur, nxt = inp[k], inp[(k + 1) % len(inp)]
            sc, sn = side(cur), side(nxt)
            if sc >= 0:
                out.append(cur)
            if (sc >= 0) != (sn >= 0):
                t = sc / (sc - sn)
                out.append(cur + t * (nxt - cur))
        if not out:
            return []
    res: List[List[float]] = []
    for v in out:  # drop repeated vertices
        if not res or np.hypot(v[0] - res[-1][0], v[1] - res[-1][1]) > 1e-12:
            res.append([float(v[0]), float(v[1])])
    if len(res) > 1 and np.hypot(res[0][0] - res[-1][0], res[0][1] - res[-1][1]) <= 1e-12:
        res.pop()
    return res


# ---------------------------------------------------------------------------------------------
# Reading


def _num(v, field):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise RobotConfigError(field, f"must be a finite number, got {_short(v)}")
    try:
        x = float(v)
    except OverflowError:
        raise RobotConfigError(field, "must be a finite number, got an integer too large for a float") from None
    if not math.isfinite(x):
        raise RobotConfigError(field, f"must be a finite number, got {_short(v)}")
    return x


# Bounds of a robot config's numbers (docs/robot-config.md): far beyond any biped, and they keep
# every distance the generator computes finite; a value beyond them is refused naming its key.
# The numbers are the C++ core's (include/legmotion/input_bounds.hpp), which RobotConfig.validate()
# applies as well.
MAX_LINK_OFFSET = _bounds.MAX_LINK_OFFSET  # [m] sphere centres and sole offsets in their link frame
MAX_RADIUS = _bounds.MAX_RADIUS            # [m] collision sphere radius
MAX_SOLE_EXTENT = _bounds.MAX_SOLE_EXTENT  # [m] sole polygon vertices and ZMP points from the sole frame
MIN_SOLE_AREA = _bounds.MIN_SOLE_AREA      # [m^2] (1 cm^2): a smaller sole cannot carry a robot
MAX_JOINT_ANGLE = _bounds.MAX_JOINT_ANGLE  # [rad] joint limits, half-sitting, locked values
MAX_JOINT_SPEED = _bounds.MAX_JOINT_SPEED  # [rad/s] joint velocity limits


def _bounded(v, field, limit, unit):
    x = _num(v, field)
    if abs(x) > limit:
        raise RobotConfigError(field, f"must be within +-{limit:g} {unit}, got {x:.6g} {unit}")
    return x


def _vec(v, n, field, limit, unit="m"):
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise RobotConfigError(field, f"must be a list of {n} numbers, got {_short(v)}")
    return [_bounded(x, f"{field}[{i}]", limit, unit) for i, x in enumerate(v)]


def _str(v, field):
    if not isinstance(v, str) or not v:
        raise RobotConfigError(field, f"must be a non-empty string, got {_short(v)}")
    return v


def _mapping(v, field, what):
    if not isinstance(v, dict):
        raise RobotConfigError(field, f"must be a mapping {what}")
    return v


def _load_yaml(path: Path):
    """One YAML loader for scenarios and robot configs (legmotion.yaml_io when present)."""
    try:
        from legmotion import yaml_io  # type: ignore[attr-defined]
    except ImportError:
        yaml_io = None
    if yaml_io is not None and hasattr(yaml_io, "load_yaml_file"):
        try:
            doc = yaml_io.load_yaml_file(str(path))
        except yaml_io.YamlError as e:
            line = f"line {e.line}" if getattr(e, "line", None) else "YAML"
            raise RobotConfigError(line, f"malformed YAML: {e.problem}"[:_MAX_MESSAGE], str(path)) from None
        _refuse_duplicates(doc, "", str(path))
        return doc
    import yaml

    class _Loader(yaml.SafeLoader):
        pass

    # YAML 1.2 floats (55e-3, 1e3), as in scenarios: PyYAML's 1.1 resolver reads them as strings.
    import re
    _Loader.add_implicit_resolver(
        "tag:yaml.org,2002:float",
        re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                    |\.[0-9_]+(?:[eE][-+][0-9]+)?
                    |[-+]?\.(?:inf|Inf|INF)
                    |\.(?:nan|NaN|NAN))$""", re.X),
        list("-+0123456789."))
    try:
        if path.stat().st_size > 1_000_000:
            raise RobotConfigError("(file)", "is larger than 1 MB", str(path))
        with open(path) as f:
            return yaml.load(f, Loader=_Loader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = f"line {mark.line + 1}" if mark is not None else "YAML"
        raise RobotConfigError(line, f"malformed YAML: {str(getattr(e, 'problem', e))[:_MAX_MESSAGE]}",
                               str(path)) from None
    except (RecursionError, MemoryError):
        raise RobotConfigError("YAML", "document too deeply nested or too large", str(path)) from None
    except UnicodeDecodeError:
        raise RobotConfigError("(file)", "is not UTF-8 text", str(path)) from None


def _refuse_duplicates(node, field: str, path: str) -> None:
    """A key written twice is refused (yaml_io's mappings remember them), not silently replaced."""
    if isinstance(node, dict):
        dups = getattr(node, "duplicates", None)
        if dups:
            raise RobotConfigError(f"{field}.{dups[0]}" if field else str(dups[0])[:60], "is given twice", path)
        for k, v in node.items():
            _refuse_duplicates(v, f"{field}.{k}" if field else str(k)[:60], path)
    elif isinstance(node, list):
        for i, v in enumerate(node):
            _refuse_duplicates(v, f"{field}[{i}]", path)


def load_robot_config(name_or_path: str | os.PathLike, base_dir: str | os.PathLike | None = None):
    """Loads a bundled robot by name, or a robot config file by path.

    Returns ``(config, info)``: the ``legmotion.RobotConfig`` and a dict with the fields of
    report.json's ``robot`` section (name, urdf, root_link, joint_names, joint_roles,
    locked_joints, sole_frames, sole_polygon (the intersection of both feet), sole_polygons
    (left, right, each in its own sole frame), zmp_points, joint_limits, collision_spheres (each
    with the leg it moves with), collision_pairs) and what :func:`write_robot_urdf` needs
    (source_urdf, sole_offsets, joint_limit_overrides).
    """
    s = str(name_or_path)
    path = None
    if os.sep not in s and not s.endswith((".yaml", ".yml")):
        cand = models_dir() / s / "config.yaml"
        if not cand.is_file():
            raise RobotConfigError("robot", f"unknown robot '{s[:60]}' (bundled: {', '.join(bundled_robots())})")
        path = cand
    else:
        path = Path(s)
        if not path.is_absolute() and base_dir is not None:
            path = Path(base_dir) / path
    if not path.is_file():
        what = "is not a regular file" if path.exists() else "not found"
        raise RobotConfigError("robot", f"robot config file '{path}' {what}")
    doc = _load_yaml(path)
    try:
        return _build(doc, path)
    except RobotConfigError as e:
        raise RobotConfigError(e.field, e.what[:_MAX_MESSAGE], str(path)) from None


def _leg_joints(js, f) -> List[str]:
    """The six joints of a leg in role order, from a {role: joint} mapping or a list in role order."""
    if isinstance(js, dict):
        for k in js:
            if k not in LEG_ROLES:
                raise RobotConfigError(f"{f}.{k}", f"unknown role (roles: {', '.join(LEG_ROLES)})")
        for r in LEG_ROLES:
            if r not in js:
                raise RobotConfigError(f"{f}.{r}", "is missing")
        return [_str(js[r], f"{f}.{r}") for r in LEG_ROLES]
    if not isinstance(js, list) or len(js) != 6:
        raise RobotConfigError(f, "must map the 6 roles (" + ", ".join(LEG_ROLES) +
                               ") to joints, or list the 6 joints in that role order")
    return [_str(j, f"{f}[{i}]") for i, j in enumerate(js)]


def _polygon(v, f) -> List[List[float]]:
    if not isinstance(v, list) or len(v) < 3:
        raise RobotConfigError(f, "must list at least 3 [x, y] vertices")
    poly = [_vec(p, 2, f"{f}[{i}]", MAX_SOLE_EXTENT) for i, p in enumerate(v)]
    if polygon_area2(poly) <= 0.0:
        raise RobotConfigError(f, "must be counter-clockwise with a positive area")
    if polygon_area2(poly) / 2.0 < MIN_SOLE_AREA:
        raise RobotConfigError(f, f"has an area of {polygon_area2(poly) / 2.0:.3g} m^2: a sole of less than "
                                  f"{MIN_SOLE_AREA * 1e4:g} cm^2 cannot carry a robot")
    return poly


def _sole_polygons(v) -> Dict[str, List[List[float]]]:
    if isinstance(v, list):
        p = _polygon(v, "sole_polygon")
        return {"left": p, "right": [list(x) for x in p]}
    if not isinstance(v, dict):
        raise RobotConfigError("sole_polygon", "must be a list of [x, y] vertices or a mapping {left, right}")
    for k in v:
        if k not in ("left", "right"):
            raise RobotConfigError(f"sole_polygon.{k}", "unknown key (left, right)")
    for k in ("left", "right"):
        if k not in v:
            raise RobotConfigError(f"sole_polygon.{k}", "is missing (a list of vertices, or 'mirror')")
    if v["left"] == "mirror" and v["right"] == "mirror":
        raise RobotConfigError("sole_polygon", "left and right cannot both be 'mirror'")
    out = {}
    for k in ("left", "right"):
        if v[k] != "mirror":
            out[k] = _polygon(v[k], f"sole_polygon.{k}")
    for k, o in (("left", "right"), ("right", "left")):
        if k not in out:
            out[k] = mirror_polygon(out[o])
    return out


def _zmp_points(v):
    if v is None or v == "sole_centre":
        return _core.ZmpPoint.SoleCentre, None
    if v == "sole_frame":
        return _core.ZmpPoint.SoleFrame, None
    if not isinstance(v, dict):
        raise RobotConfigError("zmp_point", "must be 'sole_centre', 'sole_frame' or a mapping {left: [x, y], right: [x, y]}")
    for k in v:
        if k not in ("left", "right"):
            raise RobotConfigError(f"zmp_point.{k}", "unknown key (left, right)")
    for k in ("left", "right"):
        if k not in v:
            raise RobotConfigError(f"zmp_point.{k}", "is missing")
    if v["left"] == "mirror" and v["right"] == "mirror":
        raise RobotConfigError("zmp_point", "left and right cannot both be 'mirror'")
    pts = {k: _vec(v[k], 2, f"zmp_point.{k}", MAX_SOLE_EXTENT) for k in ("left", "right") if v[k] != "mirror"}
    for k, o in (("left", "right"), ("right", "left")):
        if k not in pts:
            pts[k] = [pts[o][0], -pts[o][1]]
    return _core.ZmpPoint.Custom, pts


def _joint_limits(v, leg_joints) -> Dict[str, dict]:
    v = _mapping(v, "joint_limits", "joint: {lower, upper, velocity}")
    out = {}
    for jn, lim in v.items():
        f = f"joint_limits.{jn}"
        if jn not in leg_joints:
            raise RobotConfigError(f, "is not a leg joint (only the leg joints' limits are used)")
        lim = _mapping(lim, f, "{lower: rad, upper: rad, velocity: rad/s}")
        if not lim:
            raise RobotConfigError(f, "overrides nothing (give lower, upper or velocity)")
        d = {}
        for k, x in lim.items():
            if k not in ("lower", "upper", "velocity"):
                raise RobotConfigError(f"{f}.{k}", "unknown key (lower, upper, velocity)")
            d[k] = _num(x, f"{f}.{k}")
            if k == "velocity" and d[k] > MAX_JOINT_SPEED:
                raise RobotConfigError(f"{f}.{k}", f"must be at most {MAX_JOINT_SPEED:g} rad/s, got {d[k]:.6g}")
            if k != "velocity":
                d[k] = _bounded(x, f"{f}.{k}", MAX_JOINT_ANGLE, "rad")
        if "velocity" in d and d["velocity"] <= 0:
            raise RobotConfigError(f"{f}.velocity", f"must be positive, got {d['velocity']}")
        if "lower" in d and "upper" in d and d["lower"] >= d["upper"]:
            raise RobotConfigError(f, f"lower {d['lower']} must be below upper {d['upper']}")
        out[str(jn)] = d
    return out


def _build(doc, path: Path):
    if not isinstance(doc, dict):
        raise RobotConfigError("(root)", "must be a mapping")
    for k in doc:
        if k not in _KEYS:
            raise RobotConfigError(str(k)[:60], "unknown key")
    for k in ("name", "urdf", "root_link", "legs", "sole_polygon", "half_sitting_deg", "collision_spheres"):
        if k not in doc:
            raise RobotConfigError(k, "is missing")
    cfg = _core.RobotConfig()
    cfg.name = _str(doc["name"], "name")
    cfg.urdf_path = _resolve_urdf(_str(doc["urdf"], "urdf"), path.parent)
    if not os.path.isfile(cfg.urdf_path):
        what = "is not a regular file" if os.path.exists(cfg.urdf_path) else "not found"
        raise RobotConfigError("urdf", f"file '{cfg.urdf_path}' {what}")
    cfg.root_link = _str(doc["root_link"], "root_link")

    legs = doc["legs"]
    if not isinstance(legs, dict) or set(legs) != {"left", "right"}:
        raise RobotConfigError("legs", "must have exactly the keys 'left' and 'right'")
    joints, soles, offsets = {}, {}, {}
    for side in ("left", "right"):
        leg = legs[side]
        f = f"legs.{side}"
        if not isinstance(leg, dict):
            raise RobotConfigError(f, "must be a mapping with 'joints' and 'sole_frame'")
        for k in leg:
            if k not in _LEG_KEYS:
                raise RobotConfigError(f"{f}.{k}", "unknown key")
        if "joints" not in leg:
            raise RobotConfigError(f"{f}.joints", "is missing")
        joints[side] = _leg_joints(leg["joints"], f"{f}.joints")
        soles[side] = _str(leg.get("sole_frame"), f"{f}.sole_frame")
        off = leg.get("sole_offset")
        o = _core.SoleOffset()
        if off is not None:
            fo = f"{f}.sole_offset"
            _mapping(off, fo, "{parent: link, xyz: [x, y, z], rpy: [r, p, y]}")
            for k in off:
                if k not in ("parent", "xyz", "rpy"):
                    raise RobotConfigError(f"{fo}.{k}", "unknown key (parent, xyz, rpy)")
            o.parent_link = _str(off.get("parent"), f"{fo}.parent")
            o.xyz = np.array(_vec(off.get("xyz", [0.0, 0.0, 0.0]), 3, f"{fo}.xyz", MAX_LINK_OFFSET))
            o.rpy = np.array(_vec(off.get("rpy", [0.0, 0.0, 0.0]), 3, f"{fo}.rpy", MAX_JOINT_ANGLE, "rad"))
            offsets[side] = {"parent": o.parent_link, "xyz": list(map(float, o.xyz)),
                             "rpy": list(map(float, o.rpy))}
        setattr(cfg, f"{side}_sole_offset", o)
    cfg.left_leg_joints, cfg.right_leg_joints = joints["left"], joints["right"]
    cfg.left_sole_frame, cfg.right_sole_frame = soles["left"], soles["right"]
    joint_names = joints["right"] + joints["left"]
    if len(set(joint_names)) != 12:
        dup = next(j for j in joint_names if joint_names.count(j) > 1)
        side = "left" if dup in joints["left"] and dup in joints["right"] else \
            ("left" if joints["left"].count(dup) > 1 else "right")
        raise RobotConfigError(f"legs.{side}.joints", f"joint '{dup}' is listed twice")
    urdf_joints = {j.get("name") for j in _parse_urdf(cfg.urdf_path).findall("joint")}
    for side in ("left", "right"):
        for k, jn in enumerate(joints[side]):
            if jn not in urdf_joints:  # named as written: joints[3] in a list, joints.knee in a mapping
                key = f".{LEG_ROLES[k]}" if isinstance(legs[side]["joints"], dict) else f"[{k}]"
                raise RobotConfigError(f"legs.{side}.joints{key}", f"joint {_short(jn)} is not in the URDF")

    locked = doc.get("locked_joints") or {}
    _mapping(locked, "locked_joints", "joint: value [rad]")
    for k in locked:
        if k in joint_names:
            raise RobotConfigError(f"locked_joints.{k}", "is a leg joint: a leg joint cannot be locked")
    cfg.locked_joints = {str(k): _bounded(v, f"locked_joints.{k}", MAX_JOINT_ANGLE, "rad")
                         for k, v in locked.items()}

    polys = _sole_polygons(doc["sole_polygon"])
    same = polys["left"] == polys["right"]
    cfg.sole_polygon = [np.array(p) for p in polys["left"]]
    if not same:
        cfg.left_sole_polygon = [np.array(p) for p in polys["left"]]
        cfg.right_sole_polygon = [np.array(p) for p in polys["right"]]
        cfg.sole_polygon = [np.array(p) for p in polygon_intersection(polys["left"], polys["right"])] \
            if len(polygon_intersection(polys["left"], polys["right"])) >= 3 else cfg.left_sole_polygon

    mode, pts = _zmp_points(doc.get("zmp_point"))
    cfg.zmp_point = mode
    if pts is not None:
        cfg.left_zmp_point = np.array(pts["left"])
        cfg.right_zmp_point = np.array(pts["right"])

    overrides = _joint_limits(doc.get("joint_limits") or {}, joint_names)
    lims = {}
    for jn, d in overrides.items():
        o = _core.JointLimitOverride()
        for k, x in d.items():
            setattr(o, k, x)
        lims[jn] = o
    cfg.joint_limits = lims

    hs = _mapping(doc["half_sitting_deg"], "half_sitting_deg", "joint: degrees")
    for k in hs:
        if k not in joint_names:
            raise RobotConfigError(f"half_sitting_deg.{k}", "is not a leg joint")
    missing = [j for j in joint_names if j not in hs]
    if missing:
        raise RobotConfigError(f"half_sitting_deg.{missing[0]}", "is missing")
    cfg.half_sitting = np.array([math.radians(_bounded(hs[j], f"half_sitting_deg.{j}", 360.0, "deg"))
                                 for j in joint_names])

    spheres = doc["collision_spheres"]
    if not isinstance(spheres, list) or not spheres:
        raise RobotConfigError("collision_spheres", "must be a non-empty list (the legs are kept apart by them)")
    out_spheres, info_spheres = [], []
    for i, s in enumerate(spheres):
        f = f"collision_spheres[{i}]"
        if not isinstance(s, dict):
            raise RobotConfigError(f, "must be a mapping name/link/center/radius")
        for k in s:
            if k not in ("name", "link", "center", "radius", "beyond_sole"):
                raise RobotConfigError(f"{f}.{k}", "unknown key")
        for k in ("name", "link", "center", "radius"):
            if k not in s:
                raise RobotConfigError(f"{f}.{k}", "is missing")
        sp = _core.CollisionSphere()
        sp.name = _str(s["name"], f"{f}.name")
        sp.link = _str(s["link"], f"{f}.link")
        sp.center = np.array(_vec(s["center"], 3, f"{f}.center", MAX_LINK_OFFSET))
        sp.radius = _num(s["radius"], f"{f}.radius")
        if not 0 < sp.radius <= MAX_RADIUS:
            raise RobotConfigError(f"{f}.radius", f"must be positive and at most {MAX_RADIUS:g} m, got {sp.radius:.6g}")
        out_spheres.append(sp)
        info_spheres.append({"name": sp.name, "link": sp.link, "center": list(map(float, sp.center)),
                             "radius": sp.radius})
        if "beyond_sole" in s:  # why a foot sphere may reach beyond its sole (robot check warns)
            reason = s["beyond_sole"]
            if not isinstance(reason, str) or not reason.strip():
                raise RobotConfigError(f"{f}.beyond_sole", "must be a non-empty text: the reason the sphere may "
                                       "reach beyond its sole")
            info_spheres[-1]["beyond_sole"] = " ".join(reason.split())
    cfg.collision_spheres = out_spheres

    pairs = doc.get("collision_pairs", "left_vs_right")
    names = [s["name"] for s in info_spheres]
    if pairs == "left_vs_right":
        left_links, right_links = _leg_links(cfg.urdf_path, joints, offsets, soles)
        lefts = [s["name"] for s in info_spheres if s["link"] in left_links]
        rights = [s["name"] for s in info_spheres if s["link"] in right_links]
        if not lefts or not rights:
            side = "left" if not lefts else "right"
            raise RobotConfigError("collision_spheres", f"no sphere is on the {side} leg: left_vs_right gives no pair")
        pair_list = [[a, b] for a in lefts for b in rights]
    elif isinstance(pairs, list):
        pair_list = []
        for i, p in enumerate(pairs):
            if not isinstance(p, (list, tuple)) or len(p) != 2:
                raise RobotConfigError(f"collision_pairs[{i}]", "must be a pair [sphere_a, sphere_b]")
            for j, n in enumerate(p):
                if n not in names:
                    raise RobotConfigError(f"collision_pairs[{i}][{j}]", f"unknown sphere {_short(n)}")
            pair_list.append([str(p[0]), str(p[1])])
    else:
        raise RobotConfigError("collision_pairs", "must be 'left_vs_right' or a list of pairs")
    if not pair_list:
        raise RobotConfigError("collision_pairs", "gives no pair: without a pair the legs are never kept apart")
    cfg.collision_pairs = [tuple(p) for p in pair_list]
    try:
        cfg.validate()
        model = _core.RobotModel(cfg)  # checks joints, frames and links against the URDF
    except ValueError as e:
        field, _, what = str(e).partition(": ")
        raise RobotConfigError(field, what) from None

    for i, s in enumerate(info_spheres):
        leg = model.sphere_leg(i)
        s["leg"] = ("left", "right")[leg] if leg >= 0 else None
    sole_polygons = {side: [list(map(float, p)) for p in cfg.sole_polygon_of(getattr(_core.Side, side.capitalize()))]
                     for side in ("left", "right")}
    inter = polygon_intersection(sole_polygons["left"], sole_polygons["right"])
    names12 = list(model.joint_names())
    lo, hi, vmax = model.lower_limits(), model.upper_limits(), model.velocity_limits()
    info = {
        "name": cfg.name,
        "urdf": cfg.urdf_path,
        "source_urdf": cfg.urdf_path,
        "root_link": cfg.root_link,
        "joint_names": names12,
        "joint_roles": {j: {"leg": side, "role": LEG_ROLES[k]}
                        for side in ("right", "left") for k, j in enumerate(joints[side])},
        "locked_joints": dict(cfg.locked_joints),
        "sole_frames": {"left": cfg.left_sole_frame, "right": cfg.right_sole_frame},
        "sole_polygon": inter,
        "sole_polygons": sole_polygons,
        "zmp_points": {side: list(map(float, cfg.zmp_point_of(getattr(_core.Side, side.capitalize()))))
                       for side in ("left", "right")},
        "joint_limits": {j: {"lower": float(lo[k]), "upper": float(hi[k]), "velocity": float(vmax[k])}
                         for k, j in enumerate(names12)},
        "collision_spheres": info_spheres,
        "collision_pairs": pair_list,
        "config_path": str(path.resolve()),
        "sole_offsets": offsets,
        "joint_limit_overrides": overrides,
    }
    if offsets or overrides:
        # The checker and every tool load the robot from info["urdf"]: the edited robot.
        info["urdf"] = _cache_write(robot_urdf_text(info), cfg.name)
    return cfg, info


def _leg_links(urdf_path: str, joints: dict, offsets: dict, soles: dict) -> tuple[set, set]:
    """Links moved by each leg's joints (the subtree of the leg's top-most joint), from the URDF XML."""
    root = _parse_urdf(urdf_path)
    children: dict[str, list[str]] = {}
    joint_child: dict[str, str] = {}
    for j in root.findall("joint"):
        parent, child = j.find("parent"), j.find("child")
        if parent is None or child is None:
            continue
        children.setdefault(parent.get("link"), []).append(child.get("link"))
        joint_child[j.get("name")] = child.get("link")
    for side, off in offsets.items():  # sole frames added by the config move with their parent
        children.setdefault(off["parent"], []).append(soles[side])

    def subtree(link):
        out, stack = set(), [link]
        while stack:
            l = stack.pop()
            if l in out:
                continue
            out.add(l)
            stack.extend(children.get(l, []))
        return out

    res = []
    for side in ("left", "right"):
        best: set = set()
        for i, jn in enumerate(joints[side]):
            if jn not in joint_child:
                raise RobotConfigError(f"legs.{side}.joints", f"joint '{jn}' is not in the URDF")
            sub = subtree(joint_child[jn])
            if len(sub) > len(best):
                best = sub
        res.append(best)
    return res[0], res[1]
