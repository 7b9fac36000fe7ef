"""The result table of a sweep: Parquet parts while it runs, one sorted table at the end.

While a sweep runs, finished rows are appended in parts (``DIR/parts/part-NNNNNN.parquet``,
each written whole under a temporary name and renamed), so an interrupted sweep loses at most
the rows of the last two seconds; on resume the parts say which points are done. At the end the rows are
sorted by point and written as ``DIR/points.parquet``; the parts are removed.

Columns: ``point`` (int64), the varied parameters (float64; ``robot``, ``push_direction``,
``controller`` string), then :data:`legmotion.sweep.point.RESULT_COLUMNS`, then for closed-loop
sweeps :data:`legmotion.sweep.closed_point.CLOSED_LOOP_COLUMNS`.
"""
from __future__ import annotations

import glob
import os
import time
from typing import Any, Dict, List, Optional, Sequence, Set

from legmotion.sweep.point import RESULT_COLUMNS
from legmotion.sweep.spec import PARAMETERS

__all__ = ["TABLE_FILE", "PARTS_DIR", "schema", "PartWriter", "done_points", "read_parts",
           "write_table", "read_table"]

TABLE_FILE = "points.parquet"
PARTS_DIR = "parts"


def _pa():
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:  # pragma: no cover - the [sweep] extra
        from legmotion.sweep.extras import missing_extra
        raise missing_extra("pyarrow") from None
    return pa, pq


def schema(parameters: Sequence[str], closed_loop: bool = False):
    """The table's schema; ``closed_loop``: with :data:`legmotion.sweep.closed_point.CLOSED_LOOP_COLUMNS`."""
    pa, _ = _pa()
    kinds = {"str": pa.string(), "bool": pa.bool_(), "int": pa.int64(), "float": pa.float64()}
    fields = [pa.field("point", pa.int64())]
    fields += [pa.field(p, pa.string() if PARAMETERS[p].text else pa.float64()) for p in parameters]
    fields += [pa.field(n, kinds[k]) for n, k in RESULT_COLUMNS.items()]
    if closed_loop:
        from legmotion.sweep.closed_point import CLOSED_LOOP_COLUMNS
        fields += [pa.field(n, kinds[k]) for n, k in CLOSED_LOOP_COLUMNS.items()]
    return pa.schema(fields)


def _to_table(rows: List[Dict[str, Any]], sch):
    pa, _ = _pa()
    return pa.Table.from_pydict({f.name: [r[f.name] for r in rows] for f in sch}, schema=sch)


def _write_atomic(table, path: str) -> None:
    _, pq = _pa()
    tmp = os.path.join(os.path.dirname(path), "." + os.path.basename(path) + f".{os.getpid()}.tmp")
    pq.write_table(table, tmp)
    os.replace(tmp, path)


class PartWriter:
    """Collects rows and writes a part every ``flush_rows`` rows or ``flush_s`` seconds."""

    def __init__(self, out_dir: str, parameters: Sequence[str], flush_rows: Optional[int] = None,
                 flush_s: float = 2.0, closed_loop: bool = False):
        self.dir = os.path.join(out_dir, PARTS_DIR)
        os.makedirs(self.dir, exist_ok=True)
        self.schema = schema(parameters, closed_loop)
        # LEGMOTION_SWEEP_FLUSH_ROWS: rows per part (tests interrupt a sweep after its first row)
        self.flush_rows = flush_rows or int(os.environ.get("LEGMOTION_SWEEP_FLUSH_ROWS", "512"))
        self.flush_s = flush_s
        self.rows: List[Dict[str, Any]] = []
        self.last = time.monotonic()
        existing = [int(os.path.basename(p)[5:11]) for p in glob.glob(os.path.join(self.dir, "part-*.parquet"))]
        self.next = max(existing, default=-1) + 1

    def add(self, row: Dict[str, Any]) -> None:
        self.rows.append(row)
        if len(self.rows) >= self.flush_rows or time.monotonic() - self.last >= self.flush_s:
            self.flush()

    def flush(self) -> None:
        self.last = time.monotonic()
        if not self.rows:
            return
        _write_atomic(_to_table(self.rows, self.schema),
                      os.path.join(self.dir, f"part-{self.next:06d}.parquet"))
        self.next += 1
        self.rows = []


def read_parts(out_dir: str, parameters: Sequence[str], closed_loop: bool = False):
    """Every row written so far (a pyarrow Table, unsorted; duplicates of a point removed)."""
    pa, pq = _pa()
    sch = schema(parameters, closed_loop)
    paths = sorted(glob.glob(os.path.join(out_dir, PARTS_DIR, "part-*.parquet")))
    tables = []
    for p in paths:
        try:
            t = pq.read_table(p)
        except Exception:  # noqa: BLE001 - a part cut short (cannot happen with renames, but safe)
            continue
        if t.schema.equals(sch):
            tables.append(t)
    final = os.path.join(out_dir, TABLE_FILE)
    if os.path.exists(final):
        t = pq.read_table(final)
        if t.schema.equals(sch):
            tables.append(t)
    if not tables:
        return sch.empty_table()
    table = pa.concat_tables(tables)
    import numpy as np
    pts = table.column("point").to_numpy()
    _, first = np.unique(pts, return_index=True)
    return table.take(pa.array(np.sort(first)))


def done_points(out_dir: str, parameters: Sequence[str], closed_loop: bool = False) -> Set[int]:
    t = read_parts(out_dir, parameters, closed_loop)
    return set(t.column("point").to_pylist())


def write_table(out_dir: str, parameters: Sequence[str], closed_loop: bool = False):
    """Sorts every written row by point into DIR/points.parquet and removes the parts."""
    pa, _ = _pa()
    table = read_parts(out_dir, parameters, closed_loop)
    import pyarrow.compute as pc
    table = table.take(pc.sort_indices(table, sort_keys=[("point", "ascending")]))
    _write_atomic(table, os.path.join(out_dir, TABLE_FILE))
    for p in glob.glob(os.path.join(out_dir, PARTS_DIR, "part-*.parquet")):
        os.unlink(p)
    try:
        os.rmdir(os.path.join(out_dir, PARTS_DIR))
    except OSError:
        pass
    return table


def read_table(path: str):
    """The table of a finished sweep (path of the folder or of points.parquet)."""
    _, pq = _pa()
    if os.path.isdir(path):
        path = os.path.join(path, TABLE_FILE)
    return pq.read_table(path)
