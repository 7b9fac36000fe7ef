"""The ``legmotion`` command.

``legmotion run SCENARIO --out DIR`` runs a scenario file and writes DIR (trajectory.csv,
footprints.json, report.json, figures/). Exit status (shared/spec/output-format.md): 0 success
(the walk completed and every check held); 1 the input was accepted but the run is not a
success (the files are written, with ``success: false`` and the reason in ``failure``); 2 the
input was refused: one line on stderr naming the key, nothing written; 3 an internal error: one
line on stderr (the traceback with ``--debug``).
"""
from __future__ import annotations

import argparse
import os
import sys
from typing import List, Optional

EXIT_OK, EXIT_FAILED, EXIT_REFUSED, EXIT_INTERNAL = 0, 1, 2, 3

_DESCRIPTION = """\
Reactive leg motion generation with geometric constraints (Kanehiro et al., IROS 2010).

Runs walking scenarios through the pattern generator: footsteps in, joint trajectories out,
with self-collision avoidance, joint limits and landing position modification."""

_RUN_DESCRIPTION = """\
Run the walk described by a scenario file (YAML: a robot, a stance, footsteps and optional
reactive changes; see the project's scenario format) and write into DIR:

  trajectory.csv   one row per control cycle (joint angles, world poses, COG, ZMPs, distances)
  footprints.json  given and realized footprints, and why they differ
  report.json      success, failure reason, robot, QP size and metrics
  figures/*.png    foot trajectories, knee velocities, distances, waist height, cycle time, ZMPs

The run is a success when the walk completed and every check held (joint limits, legs at
least d_s apart, standing soles still, landings on their footprints, soles above the ground,
multi-body ZMP near the reference and inside the support polygon); report.json lists each
check with its measured value and limit.

exit status: 0 success; 1 not a success (files written, success false, the reason in failure);
2 the input was refused (one line on stderr naming the key, nothing written); 3 internal error."""


class _Parser(argparse.ArgumentParser):
    """Usage errors are refused input: exit status 2 with a one-line message."""

    def error(self, message: str):  # noqa: D401
        self.exit(EXIT_REFUSED, f"{self.prog}: error: {message} (see --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="legmotion", description=_DESCRIPTION,
                     formatter_class=argparse.RawDescriptionHelpFormatter)
    try:
        from legmotion import __version__ as version
    except Exception:  # noqa: BLE001 - the core may be missing; --help must still work
        version = "unknown"
    parser.add_argument("--version", action="version", version=f"legmotion {version}")
    parser.add_argument("--debug", action="store_true",
                        help="on an internal error, print the traceback (exit status 3)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    run = sub.add_parser("run", help="run a scenario file and write a run directory",
                         description=_RUN_DESCRIPTION,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    run.add_argument("scenario", metavar="SCENARIO", help="scenario file (YAML)")
    run.add_argument("--out", "-o", metavar="DIR", required=True,
                     help="output folder (created; an earlier run in it is replaced as a whole)")
    run.add_argument("--no-figures", action="store_true", help="do not draw the figures")
    run.add_argument("--quiet", "-q", action="store_true",
                     help="no progress bar and no summary on stderr")
    run.add_argument("--view", action="store_true",
                     help="also write DIR/view.html, the 3-D replay (as 'legmotion view DIR')")
    sim = sub.add_parser("simulate", help="replay a run directory open loop in MuJoCo",
                         description="Plays a run's joint trajectory on a free-floating MuJoCo model "
                                     "of its robot (stiff position servos, no balance control) and "
                                     "reports whether it stays up, its drift, slip and measured ZMP "
                                     "(docs/simulation.md). Exit 0: stayed up; 1: fell; 2: refused.")
    sim.add_argument("run_dir", metavar="RUN_DIR|SCENARIO",
                     help="a directory written by 'legmotion run' (open loop), or with --closed-loop "
                          "a scenario file")
    sim.add_argument("--closed-loop", action="store_true",
                     help="run the scenario's pattern generator inside the simulation (5 ms control "
                          "cycle, sensors with noise, pass-through controller) and write a run "
                          "directory to --out (docs/output-format-closed-loop.md); exit 1 if the "
                          "robot falls or the walk fails")
    sim.add_argument("--out", "-o", metavar="DIR", default=None, help="with --closed-loop: output directory")
    sim.add_argument("--no-noise", action="store_true", help="with --closed-loop: exact sensor readings")
    sim.add_argument("--bump", metavar="STEP:HEIGHT", default=None,
                     help="with --closed-loop: a rigid box HEIGHT [m] tall under footstep STEP's "
                          "landing (e.g. 2:0.005)")
    sim.add_argument("--figures", action="store_true", help="with --closed-loop: draw the figures")
    sim.add_argument("--controller", choices=("pass_through", "stabilizer", "stepper"), default="pass_through",
                     help="with --closed-loop: the controller between generator and servos "
                          "(default pass_through: open loop; stabilizer: docs/stabilizer.md; "
                          "stepper: the stabilizer and push recovery by stepping, docs/push_recovery.md)")
    sim.add_argument("--forbid-crossing", action="store_true",
                     help="with --controller stepper: landings stay at least min_lateral (0.15 m) "
                          "to their own side of the standing sole (no crossing, no narrow step)")
    sim.add_argument("--stepper-set", metavar="NAME=VALUE", action="append", default=[],
                     help="with --controller stepper: override one StepperSettings field "
                          "(repeatable, e.g. adapt_timing=false)")
    sim.add_argument("--push", metavar="TIME,FX,FY[,DURATION]", action="append", default=[],
                     help="with --closed-loop: a horizontal force [N, world axes] on the waist "
                          "link's origin from TIME [s] for DURATION [s] (default 0.1); repeatable "
                          "(beside the scenario's pushes:)")
    sim.add_argument("--stabilizer-set", metavar="NAME=VALUE", action="append", default=[],
                     help="with --controller stabilizer: override one StabilizerSettings field "
                          "(repeatable, e.g. foot_damping=false)")
    sim.add_argument("--video", metavar="FILE", default=None,
                     help="with --closed-loop: a video of the simulated robot, FILE.gif (Pillow) or "
                          "FILE.mp4 (needs imageio and imageio-ffmpeg), rendered offscreen by MuJoCo "
                          "(MUJOCO_GL=egl unless set)")
    sim.add_argument("--video-window", metavar="T0,T1", default=None,
                     help="with --video: only the simulated time T0..T1 [s]")
    sim.add_argument("--video-speed", type=float, default=1.0,
                     help="with --video: playback speed (0.5: half real time)")
    sim.add_argument("--quiet", "-q", action="store_true", help="with --closed-loop: no summary")
    sim.add_argument("--duration", type=float, default=None, help="simulated time [s] (default: the whole run)")
    sim.add_argument("--kp", type=float, default=None,
                     help="servo stiffness [N m/rad] (default 1e5; open loop: scaled to the robot, "
                          "docs/simulation.md)")
    sim.add_argument("--kd", type=float, default=None,
                     help="servo damping [N m s/rad] (default 1e3; open loop: scaled to the robot)")
    sim.add_argument("--json", metavar="PATH", default=None, help="also write the result as JSON")
    sim.add_argument("--view", action="store_true",
                     help="also write RUN_DIR/view.html with the simulated robot as a ghost")
    view = sub.add_parser("view", help="write RUN_DIR/view.html, a 3-D replay of a run",
                          description="Writes RUN_DIR/view.html: one self-contained page (no server, "
                                      "no network) that replays the run in 3-D with its time series "
                                      "(docs/view.md). Needs the 'view' extra. Exit 0: written; "
                                      "2: refused.")
    view.add_argument("run_dir", metavar="RUN_DIR", help="a directory written by 'legmotion run'")
    view.add_argument("--out", "-o", metavar="FILE", default=None,
                      help="write the page here instead of RUN_DIR/view.html")
    robot = sub.add_parser("robot", help="fit a robot config to a URDF (fit), or check a config (check)",
                           description="Robot configs: 'robot fit URDF --out CONFIG' proposes one from a URDF "
                                       "and its meshes, 'robot check CONFIG' validates, draws and walks one "
                                       "(docs/robots.md).")
    robot_sub = robot.add_subparsers(dest="robot_command", metavar="ROBOT_COMMAND", parser_class=_Parser)
    from legmotion.robot_check import add_check_parser
    from legmotion.robot_fit import add_fit_parser

    add_fit_parser(robot_sub)
    add_check_parser(robot_sub)
    from legmotion.sweep.command import add_parser as add_sweep_parser  # issue 21
    add_sweep_parser(sub)
    for name, p in sub.choices.items():
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="on an internal error, print the traceback (exit status 3)")
    return parser


def _summary(result) -> str:
    m = result.report.get("metrics", {})

    def fmt(v, unit="", scale=1.0, digits=4):
        return "n/a" if v is None else f"{v * scale:.{digits}g}{unit}"

    ct = m.get("cycle_time_us") or {}
    head = ("success: the walk completed and every check held" if result.success
            else f"not a success: {result.failure}")
    failed = [n for n, c in (result.report.get("checks") or {}).items() if not c.get("passed")]
    if failed:
        head += f"\n  failed checks: {', '.join(failed)}"
    return (f"{head}\n"
            f"  steps {result.report.get('steps_completed')}/{result.report.get('steps')}, "
            f"min distance {fmt(m.get('min_distance'), ' m')}, "
            f"max joint velocity ratio {fmt(m.get('max_joint_velocity_ratio'))}, "
            f"max ZMP error {fmt(m.get('max_zmp_error'), ' m')}, "
            f"landing modifications {m.get('landing_modifications')}\n"
            f"  cycle time median {fmt(ct.get('median'), ' us', digits=3)}, "
            f"max {fmt(ct.get('max'), ' us', digits=3)}\n"
            f"  written to {result.out_dir}")


def _run(args) -> int:
    from legmotion.run_folder import RunFolderError, check_out_dir
    from legmotion.scenario import ScenarioError, load_scenario

    try:
        check_out_dir(args.out)
    except RunFolderError as e:
        sys.stderr.write(f"--out: {e}\n")
        return EXIT_REFUSED
    try:
        scenario = load_scenario(args.scenario)
        from legmotion.run import execute_run, prepare_run

        prep = prepare_run(scenario)
    except ScenarioError as e:
        sys.stderr.write(f"{e}\n")
        return EXIT_REFUSED
    try:
        result = execute_run(prep, args.out, progress=not args.quiet, figures=not args.no_figures)
    except RunFolderError as e:
        sys.stderr.write(f"--out: {e}\n")
        return EXIT_REFUSED
    if not args.quiet:
        sys.stderr.write(_summary(result) + "\n")
    elif not result.success:
        sys.stderr.write(f"not a success: {result.failure}\n")
    if getattr(args, "view", False):
        code = _write_view(args.out, quiet=args.quiet)
        if code:
            return code
    return result.exit_code


def _closed_loop(args) -> int:
    from legmotion.scenario import ScenarioError, load_scenario

    if not args.out:
        sys.stderr.write("--out: required with --closed-loop\n")
        return EXIT_REFUSED
    from legmotion.run_folder import RunFolderError, check_out_dir

    try:
        check_out_dir(args.out)
    except RunFolderError as e:
        sys.stderr.write(f"--out: {e}\n")
        return EXIT_REFUSED
    from legmotion.closed_loop import ClosedLoopSettings, bump_under_step, run_closed_loop
    from legmotion.simulate import SimulationSettings

    try:
        scenario = load_scenario(args.run_dir)
        sim = SimulationSettings(**{k: v for k, v in (("kp", args.kp), ("kd", args.kd)) if v is not None})
        if args.bump:
            step, _, height = args.bump.partition(":")
            sim.bumps = [bump_under_step(scenario, int(step), float(height or 0.005))]
        def name_values(items, option):
            out = {}
            for item in items:
                name, eq, value = item.partition("=")
                if not eq:
                    raise ValueError(f"{option}: expected NAME=VALUE, got {item!r}")
                low = value.strip().lower()
                out[name.strip()] = (low in ("1", "true", "yes", "on")) if low in (
                    "0", "1", "true", "false", "yes", "no", "on", "off") else float(value)
            return out
        stab = name_values(args.stabilizer_set, "--stabilizer-set")
        stepper = name_values(args.stepper_set, "--stepper-set")
        if args.forbid_crossing:
            stepper["forbid_crossing"] = True
        from legmotion.scenario import parse_push
        pushes = [parse_push(p, scenario.end_time, k) for k, p in enumerate(args.push)]
        settings = ClosedLoopSettings(simulation=sim, duration=args.duration,
                                      noise={"enabled": False} if args.no_noise else {},
                                      stabilizer=stab, stepper=stepper, pushes=pushes)
        if stab and args.controller not in ("stabilizer", "stepper"):
            raise ValueError("--stabilizer-set: only with --controller stabilizer or stepper")
        if stepper and args.controller != "stepper":
            raise ValueError("--forbid-crossing, --stepper-set: only with --controller stepper")
        window = None
        if args.video:
            import math

            from legmotion.video import check_path
            check_path(args.video)
            os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported
            if not (args.video_speed > 0 and math.isfinite(args.video_speed)):
                raise ValueError("--video-speed: must be a positive number")
            if args.video_window:
                try:
                    window = tuple(float(v) for v in args.video_window.split(","))
                except ValueError:
                    window = ()
                if len(window) != 2 or not window[0] < window[1]:
                    raise ValueError(f"--video-window: expected T0,T1 with T0 < T1, got {args.video_window!r}")
        elif args.video_window:
            raise ValueError("--video-window: only with --video")
        sim.validate()
    except ScenarioError as e:
        sys.stderr.write(f"{e}\n")
        return EXIT_REFUSED
    except ValueError as e:
        sys.stderr.write(f"{' '.join(str(e).split())}\n")
        return EXIT_REFUSED
    try:
        result = run_closed_loop(scenario, args.out, controller=args.controller, settings=settings,
                                 progress=not args.quiet, figures=args.figures)
    except ScenarioError as e:
        sys.stderr.write(f"{e}\n")
        return EXIT_REFUSED
    except ValueError as e:  # a stabilizer setting refused
        sys.stderr.write(f"{' '.join(str(e).split())}\n")
        return EXIT_REFUSED
    if not args.quiet:
        sm = result.report["simulation"]["metrics"]
        cl = result.report["closed_loop"]
        head = "closed loop: walk completed, stayed up" if result.success else f"closed loop failed: {result.failure}"
        sys.stderr.write(
            f"{head}\n  max tilt {sm['max_tilt_deg']:.2f} deg, final waist drift "
            f"{sm['final_waist_drift']:.4f} m, ZMP - zmp_ref rms {sm['zmp_ref_error']['rms']:.4f} m, "
            f"max slip {sm['max_slip']:.4f} m\n  estimator tilt error p99 "
            f"{cl['estimator_tilt_error_deg']['p99']:.3f} deg, real-time factor "
            f"{cl['real_time_factor']:.1f} (CPU time: {cl['real_time_factor_cpu']:.1f})\n"
            f"  written to {result.out_dir}\n")
    elif not result.success:
        sys.stderr.write(f"closed loop failed: {result.failure}\n")
    if args.video:
        from legmotion.video import footstep_overlay, write_video
        pushes = list(scenario.pushes) + list(settings.pushes)
        n = write_video(scenario, result, args.video, pushes=pushes,
                        footsteps=footstep_overlay(scenario, result.report), t_range=window,
                        speed=args.video_speed)
        if not args.quiet:
            sys.stderr.write(f"  video: {args.video} ({n} frames)\n")
    if getattr(args, "view", False):  # the gt_* columns give the ghost
        code = _write_view(result.out_dir, quiet=args.quiet)
        if code:
            return code
    return result.exit_code


def _simulate(args) -> int:
    import json

    if args.closed_loop:
        return _closed_loop(args)
    if args.push:
        sys.stderr.write("--push: only with --closed-loop\n")
        return EXIT_REFUSED
    if args.video:
        sys.stderr.write("--video: only with --closed-loop\n")
        return EXIT_REFUSED

    if not os.path.isfile(os.path.join(args.run_dir, "trajectory.csv")):
        sys.stderr.write(f"RUN_DIR: {args.run_dir} holds no trajectory.csv\n")
        return EXIT_REFUSED
    from legmotion.simulate import simulate_run

    try:
        result = simulate_run(args.run_dir, args.duration, args.kp, args.kd)
    except ValueError as e:
        sys.stderr.write(f"{' '.join(str(e).split())}\n")
        return EXIT_REFUSED
    sys.stdout.write(result.summary() + "\n")
    if getattr(args, "view", False):
        from legmotion.view import ghost_from_simulation

        code = _write_view(args.run_dir, ghost=ghost_from_simulation(result))
        if code:
            return code
    if args.json:
        from legmotion.run_folder import write_file_atomic

        doc = {"stayed_up": bool(result.stayed_up), "fall_time": result.fall_time,
               "fall_reason": result.fall_reason, "metrics": result.metrics,
               "settings": dict(result.settings, duration=args.duration)}
        write_file_atomic(args.json, json.dumps(doc, indent=2, default=float))
    return 0 if result.stayed_up else 1


def _write_view(run_dir: str, ghost=None, out: Optional[str] = None, quiet: bool = False) -> int:
    """Writes the 3-D replay of a run; 0, or the exit status of a refusal (one line)."""
    if not (os.path.isfile(os.path.join(run_dir, "report.json"))
            and os.path.isfile(os.path.join(run_dir, "trajectory.csv"))):
        sys.stderr.write(f"RUN_DIR: {run_dir} holds no run (report.json, trajectory.csv)\n")
        return EXIT_REFUSED
    try:
        from legmotion.view import write_view

        view = write_view(run_dir, ghost=ghost, out=out)
    except ImportError as e:  # the 'view' extra is missing
        sys.stderr.write(f"{' '.join(str(e).split())}\n")
        return EXIT_REFUSED
    except (ValueError, KeyError, OSError) as e:  # a run folder that cannot be replayed
        sys.stderr.write(f"RUN_DIR: {run_dir}: {' '.join(str(e).split())}\n")
        return EXIT_REFUSED
    if not quiet:
        sys.stderr.write(f"replay written to {view.path} ({view.bytes / 1e6:.1f} MB, "
                         f"{view.frames} frames at {view.frame_rate:g} Hz"
                         f"{', with the simulated robot' if view.ghost else ''})\n")
    return 0


def _sweep(args) -> int:
    from legmotion.sweep.command import main as sweep_main

    return sweep_main(args)


def _robot(args) -> int:
    from legmotion.robot_check import run_check
    from legmotion.robot_fit import run_fit

    if args.robot_command is None:
        sys.stderr.write("legmotion robot: needs a command: fit or check (see --help)\n")
        return EXIT_REFUSED
    return run_fit(args) if args.robot_command == "fit" else run_check(args)


_COMMANDS = {"run": _run, "simulate": _simulate, "sweep": _sweep, "robot": _robot,
             "view": lambda args: _write_view(args.run_dir, out=args.out)}


def _one_line(text: str, limit: int = 300) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


def main(argv: Optional[List[str]] = None) -> int:
    """Console entry point; returns the exit status (``sys.exit(main())``)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help(sys.stderr)
        return EXIT_REFUSED
    command = _COMMANDS.get(args.command)
    if command is None:
        parser.error(f"unknown command {args.command}")
    from legmotion.extras import MissingExtra

    try:
        return command(args)
    except MissingExtra as e:  # an optional part is not installed: say which extra brings it
        sys.stderr.write(f"{_one_line(e)}\n")
        return EXIT_REFUSED
    except KeyboardInterrupt:
        sys.stderr.write("interrupted (nothing was written)\n")
        return 130
    except Exception as e:  # noqa: BLE001 - an internal error: one line, traceback on request
        if getattr(args, "debug", False):
            import traceback

            traceback.print_exc()
        sys.stderr.write(f"legmotion {args.command}: internal error: {type(e).__name__}: "
                         f"{_one_line(e)} (run with --debug for the traceback)\n")
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
