"""Running a sweep into a folder, resuming it after an interruption.

``run_sweep(spec, out_dir)`` writes::

    DIR/sweep.json        the spec, its digest, status (running/complete), counts, timing
    DIR/points.parquet    one row per point, sorted by point (legmotion.sweep.table)
    DIR/map.npz           landing grids only: the lookup for planners (legmotion.sweep.lookup)
    DIR/figures/*.png     landing sweeps: the feasible-stepping maps (legmotion.sweep.figures);
                          push sweeps: survived/fell over direction x impulse (push_figures)

While it runs, rows go to ``DIR/parts/``; started again on the same folder with the same spec
(same digest), it runs only the points not written yet. A folder holding another spec's sweep
is refused.
"""
from __future__ import annotations

import json
import math
import os
import platform
import time
from collections import Counter
from typing import Any, Callable, Dict, Optional

from legmotion.sweep.spec import SweepSpec, SweepSpecError
from legmotion.sweep import engines, table

__all__ = ["run_sweep", "SweepResult", "STATUS_FILE"]

STATUS_FILE = "sweep.json"


class SweepResult(dict):
    """The final sweep.json document (a dict), with the table as ``.table``."""
    table: Any = None


def _write_json(path: str, doc: Dict[str, Any]) -> None:
    tmp = path + f".{os.getpid()}.tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(doc, f, indent=2, default=str, allow_nan=False)
        f.write("\n")
    os.replace(tmp, path)


def _clean(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value


def code_identity() -> str:
    """The build that computes the rows: the version and a hash of the compiled core (a resume
    with another build is refused, its rows could differ)."""
    import hashlib
    import legmotion
    from legmotion import _core
    h = hashlib.sha256()
    with open(_core.__file__, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return f"{getattr(legmotion, '__version__', '?')}+{h.hexdigest()[:16]}"


def _cpu_seconds() -> tuple:
    """CPU time [s] of this process (the supervisor) and of its finished children (the local
    workers, once joined)."""
    import resource
    own = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, kids.ru_utime + kids.ru_stime


def run_sweep(spec: SweepSpec, out_dir: str, engine: str = "local", workers: Optional[int] = None,
              ray_address: str = "auto", runner: str = engines.DEFAULT_RUNNER,
              figures: bool = True, log: Callable[[str], None] = lambda s: None,
              progress: Optional[Callable[[int, int], None]] = None) -> SweepResult:
    """Runs (or resumes) the sweep into ``out_dir``; returns the final sweep.json document."""
    out_dir = os.path.abspath(out_dir)
    os.makedirs(out_dir, exist_ok=True)
    status_path = os.path.join(out_dir, STATUS_FILE)
    digest = spec.digest()
    if os.path.exists(status_path):
        try:
            with open(status_path, encoding="utf-8") as f:
                old = json.load(f)
        except (OSError, ValueError):
            old = {}
        if old.get("digest") != digest:
            raise SweepSpecError("--out", f"{out_dir} holds a sweep of another specification "
                                          f"({old.get('name')!r}); give another folder")
        if old.get("code") not in (None, code_identity()):
            raise SweepSpecError("--out", f"{out_dir} holds rows written by another build of "
                                          "legmotion (its rows could differ); give another folder")
    params = spec.parameters
    cols = spec.columns()
    n = len(spec)
    closed = spec.is_closed_loop
    done = table.done_points(out_dir, params, closed)
    todo = [i for i in range(n) if i not in done]
    doc: Dict[str, Any] = {"name": spec.name, "digest": digest, "status": "running",
                           "points": n, "source": spec.source, "parameters": params,
                           "definition": spec.definition(), "engine": engine, "code": code_identity(),
                           "resumed_with_points_done": len(done)}
    _write_json(status_path, _clean(doc))
    log(f"sweep {spec.name!r}: {n} points, {len(done)} already written, {len(todo)} to run "
        f"({engine} engine)")

    writer = table.PartWriter(out_dir, params, closed_loop=closed)
    count = [0]

    def on_row(i: int, row: Dict[str, Any]) -> None:
        full: Dict[str, Any] = {"point": int(i)}
        for p in params:
            v = cols[p][i]
            full[p] = v if isinstance(v, str) else float(v)
        full.update(row)
        writer.add(full)
        count[0] += 1
        if progress is not None:
            progress(len(done) + count[0], n)

    wall = time.perf_counter()
    cpu0 = _cpu_seconds()
    try:
        if not todo:
            stats: Dict[str, Any] = {}
        elif engine == "local":
            stats = engines.run_local(spec, todo, on_row, workers=workers, runner=runner, log=log)
        elif engine == "ray":
            stats = engines.run_ray(spec, todo, on_row, address=ray_address, runner=runner, log=log)
        else:
            raise ValueError(f"engine: {engine!r} is not local or ray")
    finally:
        writer.flush()
    elapsed = time.perf_counter() - wall
    cpu1 = _cpu_seconds()
    cpu_self, cpu_kids = cpu1[0] - cpu0[0], cpu1[1] - cpu0[1]
    cpu = cpu_self + cpu_kids

    tbl = table.write_table(out_dir, params, closed)
    outcomes = Counter(tbl.column("outcome").to_pylist())
    walls = tbl.column("wall_time_s").to_pylist()
    doc.update(status="complete", outcomes=dict(outcomes),
               run={"points_run": count[0], "wall_time_s": elapsed,
                    "points_per_s": count[0] / elapsed if elapsed > 0 and count[0] else None,
                    "mean_point_wall_time_s": (sum(walls) / len(walls)) if walls else None,
                    # CPU of this process and its (finished) local workers: the cost of a point
                    # on a shared machine, where wall time measures the other sessions too
                    "cpu_time_s": cpu, "cpu_per_point_s": cpu / count[0] if count[0] else None,
                    "cpu_time_supervisor_s": cpu_self, "cpu_time_workers_s": cpu_kids,
                    "load_average": list(os.getloadavg()),
                    **stats},
               host={"machine": platform.node(), "cpus": os.cpu_count(),
                     "python": platform.python_version()})
    files = [table.TABLE_FILE]
    if spec.is_landing_grid() and not spec.is_closed_loop:  # closed loop: no realized landings
        from legmotion.sweep import lookup
        lookup.write_map(spec, tbl, out_dir)
        files.append(lookup.MAP_FILE)
    if figures and ("landing_x" in params and "landing_y" in params):
        from legmotion.sweep import figures as figs
        try:
            files += figs.write_figures(spec, tbl, out_dir)
        except Exception as e:  # noqa: BLE001 - figures never lose a sweep
            doc.setdefault("warnings", []).append(f"figures: {e}")
    if spec.is_push_sweep():
        from legmotion.sweep import push_figures
        doc["survivable_impulse"] = push_figures.survivable_impulse(spec, tbl)
        if figures:
            try:
                files += push_figures.write_figures(spec, tbl, out_dir)
            except Exception as e:  # noqa: BLE001 - figures never lose a sweep
                doc.setdefault("warnings", []).append(f"push figures: {e}")
    doc["files"] = files
    _write_json(status_path, _clean(doc))
    result = SweepResult(doc)
    result.table = tbl
    return result
