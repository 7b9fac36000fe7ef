"""Run folders: the one place that writes and reads what a run leaves on disk.

A run folder (``shared/spec/output-format.md``) holds ``report.json``, ``trajectory.csv``,
``footprints.json``, ``figures/*.png`` and, added later by other commands, simulation results
and replays. It is complete or absent:

- :class:`RunFolderWriter` builds the folder under a temporary name beside the target
  (``.<name>.partial-XXXX``) and moves it into place in :meth:`~RunFolderWriter.commit`, so an
  interrupted run leaves nothing that looks like a finished run; an earlier run in the target
  folder is replaced as a whole (no stale file survives beside the new ones); a folder that
  holds anything but a run is never overwritten.
- :func:`add_file` writes one more file into a finished run folder atomically (a temporary name
  in the folder, then ``os.replace``).
- :func:`read_run` reads a run folder back (used by ``figures``, ``simulate``, ``view`` and the
  checks).

The trajectory is streamed: :class:`TrajectoryWriter` writes rows as they come, so a walk of
any length needs memory for a few rows only.
"""
from __future__ import annotations

import csv
import json
import math
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from typing import Any, Dict, Iterable, List, Optional, Sequence

import numpy as np

__all__ = ["TRAJECTORY_FILE", "FOOTPRINTS_FILE", "REPORT_FILE", "FIGURES_DIR", "ROBOT_URDF_FILE", "RunFolderError",
           "RunFolderWriter", "TrajectoryWriter", "RunData", "read_run", "add_file",
           "write_file_atomic", "dump_json", "check_out_dir", "is_run_folder"]

TRAJECTORY_FILE = "trajectory.csv"
FOOTPRINTS_FILE = "footprints.json"
REPORT_FILE = "report.json"
FIGURES_DIR = "figures"
ROBOT_URDF_FILE = "robot.urdf"  # the robot as the run used it (report.json's robot.urdf)
# Files that mark a folder as a run folder (an earlier run may be replaced).
_RUN_MARKERS = (REPORT_FILE, TRAJECTORY_FILE)


class RunFolderError(ValueError):
    """A folder cannot receive or does not hold a run; the message names the folder."""


def _file_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _dir_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o777 & ~mask


def write_file_atomic(path: str, data) -> None:
    """Writes ``data`` (str or bytes) to ``path`` whole or not at all: a temporary file in the
    same folder, renamed over ``path``."""
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data.encode("utf-8") if isinstance(data, str) else data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, _file_mode())  # mkstemp creates 0600
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _json_safe(value):
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, np.generic):
        return _json_safe(value.item())
    if isinstance(value, np.ndarray):
        return _json_safe(value.tolist())
    return value


def dump_json(value) -> str:
    """JSON text of ``value`` with every non-finite number written as null."""
    return json.dumps(_json_safe(value), indent=2, allow_nan=False) + "\n"


def is_run_folder(path: str) -> bool:
    return os.path.isdir(path) and any(os.path.isfile(os.path.join(path, m)) for m in _RUN_MARKERS)


def check_out_dir(path: str) -> str:
    """The absolute target folder, or RunFolderError saying why it cannot receive a run.

    Refused: an empty name; a path that exists and is not a folder; a folder that holds
    anything but an earlier run (it would be replaced as a whole); a parent that cannot be
    written.
    """
    if not isinstance(path, str) or not path.strip():
        raise RunFolderError("the output folder name is empty")
    target = os.path.abspath(path)
    if os.path.exists(target):
        if not os.path.isdir(target):
            raise RunFolderError(f"{path} exists and is not a directory")
        if os.listdir(target) and not is_run_folder(target):
            raise RunFolderError(f"{path} is not empty and holds no run (it would be replaced)")
    parent = os.path.dirname(target)
    probe = parent
    while probe and not os.path.exists(probe):
        probe = os.path.dirname(probe)
    if probe and (not os.path.isdir(probe) or not os.access(probe, os.W_OK | os.X_OK)):
        raise RunFolderError(f"{path} cannot be created in {probe}")
    return target


class TrajectoryWriter:
    """Streams trajectory.csv: one header row, then rows at full precision (``repr``)."""

    def __init__(self, path: str, header: Sequence[str]):
        self.header = list(header)
        self._f = open(path, "w", newline="", buffering=1 << 20)
        self._f.write(",".join(self.header) + "\n")
        self.rows = 0

    @staticmethod
    def format(value) -> str:
        if isinstance(value, str):
            return value
        if isinstance(value, (bool, np.bool_)):
            return "1" if value else "0"
        if isinstance(value, (int, np.integer)):
            return str(int(value))
        return repr(float(value))  # shortest exact round trip

    def write_row(self, values: Sequence) -> None:
        if len(values) != len(self.header):
            raise ValueError(f"trajectory row has {len(values)} values for {len(self.header)} columns")
        self._f.write(",".join(self.format(v) for v in values) + "\n")
        self.rows += 1

    def close(self) -> None:
        if not self._f.closed:
            self._f.flush()
            os.fsync(self._f.fileno())
            self._f.close()


class RunFolderWriter:
    """Writes a run folder under a temporary name and moves it into place on :meth:`commit`.

    Use as a context manager: leaving the block by an exception removes the partial folder and
    leaves any earlier run in the target untouched.
    """

    def __init__(self, out_dir: str):
        self.target = check_out_dir(out_dir)
        parent = os.path.dirname(self.target)
        try:  # what the checks above cannot foresee (/proc, a read-only or full file system)
            os.makedirs(parent, exist_ok=True)
            self.path = tempfile.mkdtemp(prefix=f".{os.path.basename(self.target)}.partial-", dir=parent)
        except OSError as e:
            raise RunFolderError(f"{out_dir} cannot be created: {e.strerror or e}") from None
        os.chmod(self.path, _dir_mode())
        self.files: List[str] = []
        self._trajectory: Optional[TrajectoryWriter] = None
        self.committed = False

    def file(self, name: str) -> str:
        """Path of ``name`` inside the folder being written (sub-folders are created)."""
        p = os.path.join(self.path, name)
        os.makedirs(os.path.dirname(p), exist_ok=True)
        return p

    def trajectory(self, header: Sequence[str]) -> TrajectoryWriter:
        self._trajectory = TrajectoryWriter(self.file(TRAJECTORY_FILE), header)
        self.files.append(TRAJECTORY_FILE)
        return self._trajectory

    def write_json(self, name: str, value) -> None:
        self.write(name, dump_json(value))

    def write(self, name: str, data) -> None:
        with open(self.file(name), "wb") as f:
            f.write(data.encode("utf-8") if isinstance(data, str) else data)
        self.files.append(name)

    def commit(self) -> str:
        """Moves the folder into place (replacing an earlier run there); returns its path."""
        if self._trajectory is not None:
            self._trajectory.close()
        old = None
        if os.path.exists(self.target):
            check_out_dir(self.target)  # still a run folder (or empty)?
            old = tempfile.mkdtemp(prefix=f".{os.path.basename(self.target)}.old-",
                                   dir=os.path.dirname(self.target))
            os.rmdir(old)
            os.replace(self.target, old)
        os.replace(self.path, self.target)
        self.committed = True
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return self.target

    def abort(self) -> None:
        if self._trajectory is not None:
            try:
                self._trajectory.close()
            except OSError:
                pass
        if not self.committed:
            shutil.rmtree(self.path, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None or not self.committed:
            self.abort()
        return False


def add_file(run_dir: str, name: str, data) -> str:
    """Adds (or replaces) one file in a finished run folder, atomically."""
    if not is_run_folder(run_dir):
        raise RunFolderError(f"{run_dir} holds no run (no {REPORT_FILE})")
    path = os.path.join(run_dir, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    write_file_atomic(path, data)
    return path


# ---------------------------------------------------------------------------------------------
# Reading


@dataclass
class RunData:
    """A run folder read back: report, footprints and the trajectory's columns."""

    path: str
    report: Dict[str, Any]
    footprints: List[Dict[str, Any]]
    columns: Dict[str, np.ndarray] = field(default_factory=dict)  # float, or object for text

    @property
    def rows(self) -> int:
        t = self.columns.get("t")
        return 0 if t is None else len(t)

    def stack(self, names: Iterable[str]) -> np.ndarray:
        """Columns side by side, (rows, len(names))."""
        return np.stack([self.columns[n] for n in names], axis=1)

    def pose(self, prefix: str) -> np.ndarray:
        """(rows, 7) x, y, z, qx, qy, qz, qw of ``waist``, ``lsole`` or ``rsole``."""
        return self.stack(f"{prefix}_{s}" for s in ("x", "y", "z", "qx", "qy", "qz", "qw"))


def _read_json(path: str):
    try:
        with open(path) as f:
            return json.load(f)
    except FileNotFoundError:
        raise RunFolderError(f"{path} is missing") from None
    except (OSError, ValueError) as e:
        raise RunFolderError(f"{path} cannot be read: {e}") from None


def read_trajectory(path: str, columns: Optional[Iterable[str]] = None,
                    every: int = 1) -> Dict[str, np.ndarray]:
    """trajectory.csv as columns: float arrays where every value parses, text otherwise.

    ``columns`` reads only those, ``every`` only every k-th row (the first included): both keep
    long walks cheap.
    """
    try:
        f = open(path, newline="")
    except FileNotFoundError:
        raise RunFolderError(f"{path} is missing") from None
    with f:
        reader = csv.reader(f)
        try:
            head = next(reader)
        except StopIteration:
            raise RunFolderError(f"{path} is empty") from None
        wanted = list(head) if columns is None else [c for c in columns if c in head]
        idx = [head.index(c) for c in wanted]
        raw: List[List[str]] = [[] for _ in idx]
        for k, row in enumerate(reader):
            if k % every:
                continue
            if len(row) != len(head):
                raise RunFolderError(f"{path}: row {reader.line_num} has {len(row)} values "
                                     f"for {len(head)} columns")
            for out, j in zip(raw, idx):
                out.append(row[j])
    cols: Dict[str, np.ndarray] = {}
    for name, vals in zip(wanted, raw):
        try:
            cols[name] = np.array(vals, dtype=float)
        except ValueError:
            cols[name] = np.array(vals, dtype=object)
    return cols


def read_run(run_dir: str, columns: Optional[Iterable[str]] = None) -> RunData:
    """Reads a run folder (RunFolderError naming what is missing or unreadable)."""
    if not os.path.isdir(run_dir):
        raise RunFolderError(f"{run_dir} is not a directory")
    report = _read_json(os.path.join(run_dir, REPORT_FILE))
    footprints = _read_json(os.path.join(run_dir, FOOTPRINTS_FILE))
    cols = read_trajectory(os.path.join(run_dir, TRAJECTORY_FILE), columns)
    return RunData(path=os.path.abspath(run_dir), report=report, footprints=footprints, columns=cols)
