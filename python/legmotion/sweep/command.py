"""``legmotion sweep SPEC.yaml --out DIR``: the subcommand (added to the parser by legmotion.cli).

Exit status: 0 every point has its row (whatever the points' outcomes: they are the data);
2 the spec or the options were refused (one line naming the field); 3 an internal error.
"""
from __future__ import annotations

import argparse
import sys
import time

__all__ = ["add_parser", "main"]

_DESCRIPTION = """\
Run many walks from one base scenario: a grid or random samples over the landing of a step
(x, y, yaw relative to the standing sole), timing, step height or robot, each through the
in-process generator and verdict; or over a push (push_impulse/push_force, push_direction/
push_direction_deg, push_time, push_duration) and the controller, each point closed loop as
'legmotion simulate --closed-loop' runs it, with the survival test. Writes into DIR:

  points.parquet   one row per point: parameters, outcome, failed check, realized landing,
                   modified_by, min leg distance, ZMP margin, relaxed cycles, wall time
  map.npz          landing grids: the lookup for footstep planners (legmotion.sweep.SteppingMap)
  figures/*.png    landing sweeps: feasible-stepping maps per yaw and timing;
                   push sweeps: survived/fell over direction and impulse (polar)
  sweep.json       the spec, its digest, status, counts and timing

Started again on the same DIR with the same spec, a sweep resumes where it stopped.

exit status: 0 every point ran (each point's own outcome is in the table); 2 the spec was
refused (one line naming the field); 3 internal error."""


def add_parser(sub) -> argparse.ArgumentParser:
    p = sub.add_parser("sweep", help="run a sweep of walks (grid or random) into a table and maps",
                       description=_DESCRIPTION, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("spec", metavar="SPEC", help="sweep file (YAML; docs/sweeps.md)")
    p.add_argument("--out", "-o", metavar="DIR", required=True, help="output directory")
    p.add_argument("--ray", metavar="ADDRESS", default=None,
                   help="run on an existing Ray cluster: 'auto' or HOST:PORT (default: local processes)")
    p.add_argument("--workers", "-j", type=int, default=None,
                   help="local worker processes (default: every core this process may use)")
    p.add_argument("--no-figures", action="store_true", help="do not draw the maps")
    p.add_argument("--quiet", "-q", action="store_true", help="no progress on stderr")
    return p


def main(args) -> int:
    from legmotion.sweep.spec import SweepSpecError, load_sweep_spec
    quiet = args.quiet
    if args.workers is not None and args.workers < 1:
        sys.stderr.write(f"--workers: must be at least 1, got {args.workers}\n")
        return 2
    if not args.out:
        sys.stderr.write("--out: must name a directory\n")
        return 2
    try:
        spec = load_sweep_spec(args.spec)
        from legmotion.sweep.extras import require
        require("pyarrow")
        if args.ray is not None:
            require("ray")
    except SweepSpecError as e:
        sys.stderr.write(f"{e}\n")
        return 2
    except ImportError as e:
        sys.stderr.write(f"{e}\n")
        return 2

    start = time.monotonic()
    last = [0.0]

    def progress(done: int, total: int) -> None:
        now = time.monotonic()
        if quiet or (now - last[0] < 1.0 and done < total):
            return
        last[0] = now
        rate = done / max(now - start, 1e-9)
        end = "\n" if done >= total else ""
        sys.stderr.write(f"\r{done}/{total} points ({100.0 * done / total:.1f}%), {rate:.1f} points/s{end}")
        sys.stderr.flush()

    def log(text: str) -> None:
        if not quiet:
            sys.stderr.write(f"\n{text}\n")

    from legmotion.sweep.run import run_sweep
    try:
        result = run_sweep(spec, args.out, engine="ray" if args.ray else "local",
                           workers=args.workers, ray_address=args.ray or "auto",
                           figures=not args.no_figures, log=log, progress=progress)
    except SweepSpecError as e:
        sys.stderr.write(f"{e}\n")
        return 2
    if not quiet:
        counts = ", ".join(f"{k} {v}" for k, v in sorted(result["outcomes"].items()))
        run = result["run"]
        sys.stderr.write(f"sweep complete: {result['points']} points ({counts}); "
                         f"{run['points_run']} run in {run['wall_time_s']:.1f} s; "
                         f"written to {args.out}\n")
    return 0
