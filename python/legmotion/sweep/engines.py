"""Engines that run the points of a sweep: a supervised local worker pool, or a Ray cluster.

Both hand out *batches* of point indices to long-lived workers, each holding one
:class:`~legmotion.sweep.point.PointRunner` (robot models built once per worker), and give
every finished row to ``on_row(point, row)``. The rows do not depend on the engine: a point's
row is a function of the spec and the point index alone.

Local (:func:`run_local`): ``workers`` processes (default: every core this process may use),
each kept two batches ahead (the next batch waits in its pipe while it runs one). A worker
sends the rows of a batch in one message when the batch is done, and says which point it is on
through a shared slot (point index and start time: no message per point), so the supervisor
always knows the point a worker is running; a worker that dies (a crash in the C++ core,
``os.abort``...) has that point recorded as ``crashed``, one that runs a point longer than
``timeout_s`` is killed and the point recorded as ``timeout``; either way the worker is
restarted and the other points of its batches (those it had finished too: their rows died with
it) run again on the pool.

Ray (:func:`run_ray`): connects to an existing cluster (``address`` ``auto`` or
``HOST:PORT``), puts the spec once, and runs one task per batch, at most two per CPU in
flight. Workers keep their runner between tasks (a module-level cache keyed by the spec
digest). A task whose worker died is split into one task per point; a point whose own task
dies is recorded as ``crashed``.
"""
from __future__ import annotations

import importlib
import multiprocessing as mp
import os
import signal
import time
from collections import deque
from multiprocessing.connection import wait as mp_wait
from typing import Any, Callable, Deque, Dict, List, Optional, Sequence

from legmotion.sweep.point import failed_row

__all__ = ["DEFAULT_RUNNER", "run_local", "run_ray", "batches", "default_workers", "make_runner"]

DEFAULT_RUNNER = "legmotion.sweep.point:PointRunner"
OnRow = Callable[[int, Dict[str, Any]], None]

CRASHED = "the worker process died while running this point"


def default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def batches(indices: Sequence[int], size: int) -> List[List[int]]:
    idx = list(indices)
    return [idx[k:k + size] for k in range(0, len(idx), size)]


def make_runner(runner: str, spec):
    """Imports ``module:Class`` and builds it for the spec."""
    module, _, name = runner.partition(":")
    return getattr(importlib.import_module(module), name)(spec)


# ---------------------------------------------------------------------------------------------
# Local supervised pool


def _worker_main(conn, slot, spec, runner: str) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the supervisor decides when to stop
    r = make_runner(runner, spec)
    warm = getattr(r, "warm", None)
    if warm is not None:
        warm()  # imports and the base robot's models, before the first batch
    conn.send(("ready", None))
    while True:
        try:
            msg = conn.recv()
        except EOFError:
            return
        if msg is None:
            return
        rows = []
        for i in msg:
            slot[1] = time.monotonic()
            slot[0] = i
            rows.append((i, r.run(i)))
        slot[0] = -1
        conn.send(("rows", rows))


class _Worker:
    """A worker process, the batches sent to it (in order) and its slot: [point it runs or -1,
    the time it started that point]."""

    AHEAD = 2  # batches in flight per worker: the one it runs and the next

    def __init__(self, ctx, spec, runner: str):
        self.conn, child = ctx.Pipe()
        self.slot = ctx.RawArray("d", [-1.0, 0.0])
        self.proc = ctx.Process(target=_worker_main, args=(child, self.slot, spec, runner), daemon=True)
        self.proc.start()
        child.close()
        self.batches: Deque[List[int]] = deque()
        self.ready = False

    @property
    def busy(self) -> bool:
        return bool(self.batches)

    def give(self, batch: List[int]) -> None:
        self.batches.append(batch)
        self.conn.send(batch)

    def current(self) -> Optional[int]:
        """The point the worker runs now (None between points)."""
        i = int(self.slot[0])
        return i if i >= 0 else None

    def stop(self, kill: bool = False) -> None:
        if kill:
            self.proc.kill()
        else:
            try:
                self.conn.send(None)
            except (OSError, ValueError):
                pass
        self.proc.join(timeout=5)
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join(timeout=5)
        self.conn.close()


def run_local(spec, indices: Sequence[int], on_row: OnRow, workers: Optional[int] = None,
              runner: str = DEFAULT_RUNNER, log: Callable[[str], None] = lambda s: None) -> Dict[str, Any]:
    """Runs the points on a supervised pool of local processes; returns counters."""
    workers = workers or default_workers()
    todo: Deque[List[int]] = deque(batches(indices, spec.run.batch))
    n_workers = max(1, min(workers, len(todo)))
    ctx = mp.get_context("spawn")  # no inherited state (threads, open files) in workers
    pool = [_Worker(ctx, spec, runner) for _ in range(n_workers)]
    stats = {"workers": n_workers, "restarts": 0, "crashed": 0, "timeout": 0, "rerun": 0,
             "start_s": None}  # until every worker of the first pool was ready
    timeout = spec.run.timeout_s
    t_start = time.monotonic()

    def replace(k: int, point: Optional[int], outcome: str = "", message: str = "") -> None:
        """Kills worker k (if alive), records ``point`` (the one it was on, if any) as
        ``outcome`` and puts the other points of its batches back in front of the queue."""
        w = pool[k]
        w.stop(kill=True)
        rest = [i for b in w.batches for i in b if i != point]
        if point is not None:
            on_row(point, failed_row(outcome, message))
            stats[outcome] += 1
            log(f"point {point}: {message}; worker restarted")
        if rest:
            todo.extendleft(reversed(batches(rest, spec.run.batch)))
            stats["rerun"] += len(rest)
        pool[k] = _Worker(ctx, spec, runner)
        stats["restarts"] += 1

    try:
        while todo or any(w.busy for w in pool):
            for w in pool:
                while w.ready and len(w.batches) < _Worker.AHEAD and todo:
                    w.give(todo.popleft())
            waitables = [w.conn for w in pool] + [w.proc.sentinel for w in pool]
            mp_wait(waitables, timeout=0.5)
            for k, w in enumerate(pool):
                died = False
                try:
                    while w.conn.poll():
                        kind, rows = w.conn.recv()
                        if kind == "ready":
                            w.ready = True
                            if stats["start_s"] is None and all(v.ready for v in pool):
                                stats["start_s"] = time.monotonic() - t_start
                        elif kind == "rows":
                            w.batches.popleft()
                            for i, row in rows:
                                on_row(i, row)
                except (EOFError, OSError):
                    died = True
                if died or not w.proc.is_alive():
                    if not w.ready and not w.busy:
                        w.stop(kill=True)
                        raise RuntimeError("a sweep worker failed to start "
                                           f"(exit code {w.proc.exitcode})")
                    point = w.current() if w.busy else None
                    replace(k, point, "crashed", CRASHED)
                    if point is not None:
                        log(f"(exit code {w.proc.exitcode})")
                elif w.busy:
                    point = w.current()
                    if point is not None and time.monotonic() - w.slot[1] > timeout:
                        replace(k, point, "timeout", f"ran longer than its wall-time limit of {timeout:g} s")
    finally:
        for w in pool:
            w.stop(kill=bool(todo) or any(w.busy for w in pool))
    return stats


# ---------------------------------------------------------------------------------------------
# Ray

_RAY_RUNNERS: Dict[Any, Any] = {}


def _ray_batch(spec, runner: str, indices: List[int]) -> List[Any]:
    """A Ray task: the rows of a batch (the runner is kept in the worker between tasks)."""
    key = (spec.digest(), runner)
    r = _RAY_RUNNERS.get(key)
    if r is None:
        _RAY_RUNNERS.clear()
        r = _RAY_RUNNERS[key] = make_runner(runner, spec)
    return [(i, r.run(i)) for i in indices]


def _connect(ray, address: str, log: Callable[[str], None], patience_s: float = 60.0) -> None:
    """ray.init on the cluster at ``address``, tried again every 0.25 s for up to ``patience_s``
    while the cluster does not answer yet (a cluster whose ``ray start`` has just returned, on a
    busy machine), then until it has a CPU to offer (its first node registered)."""
    deadline = time.monotonic() + patience_s
    said = False
    while True:
        try:
            ray.init(address=address, log_to_driver=False, logging_level="ERROR")
            break
        except ConnectionError as e:
            try:
                ray.shutdown()
            except Exception:  # noqa: BLE001
                pass
            if time.monotonic() > deadline:
                raise
            if not said:
                log(f"Ray cluster at {address} not reachable yet ({' '.join(str(e).split())[:200]}); retrying")
                said = True
            time.sleep(0.25)
    while ray.cluster_resources().get("CPU", 0) < 1:
        if time.monotonic() > deadline:
            raise ConnectionError(f"the Ray cluster at {address} has no CPU to run points on")
        time.sleep(0.1)


def run_ray(spec, indices: Sequence[int], on_row: OnRow, address: str = "auto",
            runner: str = DEFAULT_RUNNER, log: Callable[[str], None] = lambda s: None) -> Dict[str, Any]:
    """Runs the points on an existing Ray cluster; returns counters."""
    from legmotion.sweep.extras import require
    ray = require("ray")
    started_here = not ray.is_initialized()
    if started_here:
        _connect(ray, address, log)
    try:
        cpus = max(1, int(ray.cluster_resources().get("CPU", 1)))
        task = ray.remote(num_cpus=1, max_retries=0)(_ray_batch)
        spec_ref = ray.put(spec)
        todo: Deque[List[int]] = deque(batches(indices, spec.run.batch))
        flying: Dict[Any, List[int]] = {}
        stats = {"workers": cpus, "tasks": 0, "crashed": 0, "split": 0}
        while todo or flying:
            while todo and len(flying) < 2 * cpus:
                b = todo.popleft()
                flying[task.remote(spec_ref, runner, b)] = b
                stats["tasks"] += 1
            ready, _ = ray.wait(list(flying), num_returns=1)
            for ref in ready:
                b = flying.pop(ref)
                try:
                    rows = ray.get(ref)
                except (ray.exceptions.WorkerCrashedError, ray.exceptions.RayTaskError,
                        ray.exceptions.LocalRayletDiedError, ray.exceptions.TaskUnschedulableError) as e:
                    if len(b) > 1:
                        todo.extendleft([[i] for i in reversed(b)])
                        stats["split"] += 1
                        log(f"a task of {len(b)} points failed ({type(e).__name__}); rerunning them one by one")
                    else:
                        on_row(b[0], failed_row("crashed", CRASHED))
                        stats["crashed"] += 1
                        log(f"point {b[0]}: {CRASHED} ({type(e).__name__})")
                    continue
                for i, row in rows:
                    on_row(i, row)
    finally:
        if started_here:
            ray.shutdown()
    return stats
