"""Sweeps: many walks from one base scenario, on this machine or a Ray cluster.

``legmotion sweep SPEC.yaml --out DIR`` (docs/sweeps.md). From Python::

    from legmotion.sweep import load_sweep_spec, run_sweep, SteppingMap
    spec = load_sweep_spec("scenarios/sweeps/hrp2like_feasible_stepping.yaml")
    result = run_sweep(spec, "runs/map")             # local engine, every core
    m = SteppingMap.load("runs/map")
    m.query(0.2, 0.19, 0.0)                          # what legmotion makes of this landing

Modules: :mod:`~legmotion.sweep.spec` (the sweep file), :mod:`~legmotion.sweep.point` (one point
in-process), :mod:`~legmotion.sweep.closed_point` (a closed-loop point: pushes, controllers),
:mod:`~legmotion.sweep.engines` (local pool, Ray), :mod:`~legmotion.sweep.table`
(Parquet), :mod:`~legmotion.sweep.lookup` (the planners' map), :mod:`~legmotion.sweep.figures`,
:mod:`~legmotion.sweep.push_figures`,
:mod:`~legmotion.sweep.command` (the subcommand). pyarrow and Ray (the ``[sweep]`` extra) are
imported only when needed.
"""
from legmotion.sweep.spec import (PARAMETERS, SweepSpec, SweepSpecError, load_sweep_spec,  # noqa: F401
                                  parse_sweep_spec)
from legmotion.sweep.lookup import LandingOutcome, SteppingMap, landing_outcome  # noqa: F401
from legmotion.sweep.run import run_sweep  # noqa: F401

__all__ = ["PARAMETERS", "SweepSpec", "SweepSpecError", "load_sweep_spec", "parse_sweep_spec",
           "run_sweep", "SteppingMap", "LandingOutcome", "landing_outcome"]
