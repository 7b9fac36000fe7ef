"""A feasible-stepping map for footstep planners, and the question it answers.

A landing grid sweep writes ``DIR/map.npz`` beside its table: the grid axes (the landing
``landing_x``, ``landing_y`` [m], ``landing_yaw_deg`` [deg] of the swept step in the frame of
the standing sole, and any timing or other axis), and per cell the outcome, the realized landing
(same frame, float32), how it was modified and the first failed check; its ``meta`` (JSON) holds
the base scenario, the swept step and side, the stance, the timing and the COG state the map
assumes (the walk starts at rest in the base scenario's stance: COG over the stance centre,
zero velocity, then ``initial_double_support`` before the step).

:class:`SteppingMap` answers "what will legmotion make of this landing from this stance"::

    from legmotion.sweep import SteppingMap
    m = SteppingMap.load("runs/map")                  # the folder or its map.npz
    a = m.query(0.25, 0.19, 15.0)                     # from the map (nearest cell) or by running
    a.success, a.realized, a.modified_by, a.source    # source: "map" or "run"

``run="off_grid"`` (default) runs the point when the landing is not on a grid node,
``run="never"`` always answers from the nearest cell, ``run="always"`` always runs it.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from legmotion.sweep.point import OUTCOMES
from legmotion.sweep.spec import PARAMETERS, RunSettings, SweepSpec

__all__ = ["MAP_FILE", "SteppingMap", "LandingOutcome", "write_map", "landing_outcome"]

MAP_FILE = "map.npz"
_ON_GRID = 1e-9  # a query within this of a node (in the axis unit) is on the grid
MODIFIED_BITS = {"overlap": 1, "reach": 2}


@dataclass
class LandingOutcome:
    """What legmotion makes of one landing (poses in the standing sole's frame, yaw in degrees)."""
    success: bool
    outcome: str
    failed_check: str
    failure: str
    given: Tuple[float, float, float]
    realized: Tuple[float, float, float]
    modified_by: List[str]
    source: str  # "map" (nearest cell) or "run" (the point was run)
    cell: Optional[Dict[str, float]] = None  # the grid node answered from (source "map")


def _meta(spec: SweepSpec) -> Dict[str, Any]:
    from legmotion.sweep.spec import standing_sole
    base = spec.base
    step = base["footsteps"][spec.step]
    side, standing = standing_sole(base, spec.step)
    timing = dict(base.get("timing") or {})
    return {
        "format": "legmotion stepping map 1",
        "name": spec.name, "digest": spec.digest(), "step": spec.step, "swing_side": step["side"],
        "standing_side": side,
        "standing_sole_world": None if standing is None else
        {"x": standing[0], "y": standing[1], "yaw_deg": math.degrees(standing[2])},
        "frame": "landing poses relative to the standing sole (x forward, y left, yaw in degrees)",
        "axes": [n for n, _ in spec.axes],
        "units": {n: PARAMETERS[n].unit for n, _ in spec.axes},
        "timing": {"timing": timing, "initial_double_support": base.get("initial_double_support", 1.0),
                   "final_double_support": base.get("final_double_support", 1.0)},
        "cog_state": "at rest at the start of the base scenario: COG over the stance centre, zero "
                     "velocity, then initial_double_support before the swept step's single support",
        "robot": base.get("robot"),
        "base": base, "base_dir": spec.base_dir,
        "outcomes": list(OUTCOMES), "modified_bits": MODIFIED_BITS,
    }


def write_map(spec: SweepSpec, tbl, out_dir: str) -> str:
    """Writes DIR/map.npz from the sorted table of a landing grid."""
    shape = tuple(len(v) for _, v in spec.axes)
    n = int(np.prod(shape))
    col = {name: tbl.column(name).to_pylist() for name in
           ("point", "outcome", "failed_check", "realized_x", "realized_y", "realized_yaw_deg",
            "modified_by")}
    outcome = np.full(n, OUTCOMES.index("error"), dtype=np.int8)
    checks: List[str] = [""]
    failed = np.zeros(n, dtype=np.int16)
    real = np.full((3, n), np.nan, dtype=np.float32)
    modified = np.zeros(n, dtype=np.uint8)
    for k, i in enumerate(col["point"]):
        outcome[i] = OUTCOMES.index(col["outcome"][k])
        fc = col["failed_check"][k]
        if fc not in checks:
            checks.append(fc)
        failed[i] = checks.index(fc)
        real[0, i] = col["realized_x"][k]
        real[1, i] = col["realized_y"][k]
        real[2, i] = col["realized_yaw_deg"][k]
        modified[i] = sum(MODIFIED_BITS[m] for m in col["modified_by"][k].split("+") if m)
    meta = _meta(spec)
    meta["failed_checks"] = checks
    arrays = {f"axis_{name}": np.array(values) for name, values in spec.axes}
    path = os.path.join(out_dir, MAP_FILE)
    tmp = path + f".{os.getpid()}.tmp.npz"
    np.savez_compressed(tmp, outcome=outcome.reshape(shape), failed_check=failed.reshape(shape),
                        realized_x=real[0].reshape(shape), realized_y=real[1].reshape(shape),
                        realized_yaw_deg=real[2].reshape(shape), modified=modified.reshape(shape),
                        meta=np.array(json.dumps(meta, default=str)), **arrays)
    os.replace(tmp, path)
    return path


class SteppingMap:
    """A loaded map.npz (see the module docstring)."""

    def __init__(self, arrays: Dict[str, np.ndarray], meta: Dict[str, Any]):
        self.meta = meta
        self.axes: Dict[str, np.ndarray] = {n: arrays[f"axis_{n}"] for n in meta["axes"]}
        self.outcome = arrays["outcome"]
        self.failed_check = arrays["failed_check"]
        self.realized = np.stack([arrays["realized_x"], arrays["realized_y"],
                                  arrays["realized_yaw_deg"]], axis=-1)
        self.modified = arrays["modified"]
        self._runner = None

    @classmethod
    def load(cls, path: str) -> "SteppingMap":
        if os.path.isdir(path):
            path = os.path.join(path, MAP_FILE)
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        return cls(arrays, json.loads(str(arrays["meta"])))

    def _values(self, landing_x, landing_y, landing_yaw_deg, others) -> Dict[str, Any]:
        values = dict(others)
        values["landing_x"], values["landing_y"] = float(landing_x), float(landing_y)
        if landing_yaw_deg is not None:
            values["landing_yaw_deg"] = float(landing_yaw_deg)
        for name in self.axes:
            if name not in values:
                axis = self.axes[name]
                if len(axis) != 1:
                    raise ValueError(f"{name}: the map has {len(axis)} values on this axis; give one")
                values[name] = axis[0].item()
        unknown = [k for k in values if k not in self.axes]
        if unknown:
            raise ValueError(f"{unknown[0]}: not an axis of this map (axes: {', '.join(self.axes)})")
        return values

    def nearest(self, values: Dict[str, Any]) -> Tuple[Tuple[int, ...], bool]:
        """Index of the nearest cell and whether the values are on its node."""
        idx, exact = [], True
        for name, axis in self.axes.items():
            v = values[name]
            if axis.dtype.kind in "US":
                hits = np.nonzero(axis == v)[0]
                if not hits.size:
                    raise ValueError(f"{name}: {v!r} is not on the map's axis")
                idx.append(int(hits[0]))
                continue
            k = int(np.argmin(np.abs(axis - float(v))))
            exact = exact and abs(axis[k] - float(v)) <= _ON_GRID
            idx.append(k)
        return tuple(idx), exact

    def query(self, landing_x: float, landing_y: float, landing_yaw_deg: Optional[float] = None,
              run: str = "off_grid", **others) -> LandingOutcome:
        """What legmotion makes of this landing (relative to the standing sole) from the map's
        stance: from the map's nearest cell, or by running the point (``run``)."""
        if run not in ("off_grid", "never", "always"):
            raise ValueError(f"run: {run!r} is not off_grid, never or always")
        values = self._values(landing_x, landing_y, landing_yaw_deg, others)
        idx, exact = self.nearest(values)
        if run == "always" or (run == "off_grid" and not exact):
            return self.run_point(values)
        checks = self.meta.get("failed_checks", [""])
        o = OUTCOMES[int(self.outcome[idx])]
        bits = int(self.modified[idx])
        cell = {n: self.axes[n][k].item() for n, k in zip(self.axes, idx)}
        given = (cell["landing_x"], cell["landing_y"], cell.get("landing_yaw_deg", math.nan))
        return LandingOutcome(success=o == "success", outcome=o,
                              failed_check=checks[int(self.failed_check[idx])], failure="",
                              given=given, realized=tuple(float(v) for v in self.realized[idx]),
                              modified_by=[m for m, b in MODIFIED_BITS.items() if bits & b],
                              source="map", cell=cell)

    def run_point(self, values: Dict[str, Any]) -> LandingOutcome:
        """Runs one point of the map's base scenario in this process (models built once)."""
        spec = SweepSpec(name=self.meta["name"], base=self.meta["base"], base_dir=self.meta["base_dir"],
                         step=int(self.meta["step"]), mode="grid",
                         axes=[(k, [v]) for k, v in values.items()], run=RunSettings())
        return _run_one(self, spec)


def _run_one(holder, spec: SweepSpec) -> LandingOutcome:
    from legmotion.sweep.point import PointRunner
    r = getattr(holder, "_runner", None)
    if r is None or r.spec.base != spec.base or r.spec.step != spec.step:
        r = PointRunner(spec)
        try:
            holder._runner = r
        except AttributeError:
            pass
    r.spec = spec
    row = r.run(0)
    return LandingOutcome(success=bool(row["success"]), outcome=row["outcome"],
                          failed_check=row["failed_check"], failure=row["failure"],
                          given=(row["given_x"], row["given_y"], row["given_yaw_deg"]),
                          realized=(row["realized_x"], row["realized_y"], row["realized_yaw_deg"]),
                          modified_by=[m for m in row["modified_by"].split("+") if m], source="run")


class _Holder:
    _runner = None


_DEFAULT_HOLDER = _Holder()


def landing_outcome(base, landing_x: float, landing_y: float, landing_yaw_deg: float = 0.0,
                    step: int = 0, base_dir: str = ".", **params) -> LandingOutcome:
    """Runs one landing of a base scenario (a scenario mapping or file) in this process."""
    from legmotion.sweep.spec import _load_base
    mapping, bdir, _ = _load_base(base, os.path.abspath(base_dir))
    values = {"landing_x": float(landing_x), "landing_y": float(landing_y),
              "landing_yaw_deg": float(landing_yaw_deg), **params}
    spec = SweepSpec(name="landing", base=mapping, base_dir=bdir, step=step, mode="grid",
                     axes=[(k, [v]) for k, v in values.items()], run=RunSettings())
    return _run_one(_DEFAULT_HOLDER, spec)
