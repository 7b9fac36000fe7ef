"""Open loop against the stabilizer, measured once (docs/simulation.md, "The stabilizer").

``python -m legmotion.stabilizer_eval [--robustness] [--json FILE] [SCENARIO ...]`` runs every
scenario closed loop twice, with the pass-through controller (open loop through the same path)
and with the stabilizer of docs/stabilizer.md, and prints one markdown table row per run:

- the metric of issue 18: the ZMP from the F/T sensors averaged over each 5 ms cycle against the
  generator's ``zmp_ref``, from the first lift-off to 0.5 s after the last touch-down, no window
  left out (``closed_loop.zmp_tracking``), RMS and p99;
- stays up, the largest base tilt, the final waist drift, the largest stance slip, and the
  landing error against the realized footprints (``closed_loop.landing_error``).

``--robustness`` adds the variants of the robustness table: servo gains 3x softer, friction 0.6,
a 5 mm bump under the third landing, an upper body 10 % heavier than the model, sensor noise
doubled.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
from dataclasses import replace
from typing import Any, Dict, List, Optional

from legmotion.closed_loop import (NOISE_DEFAULTS, ClosedLoopSettings, bump_under_step,
                                   run_closed_loop)
from legmotion.scenario import load_scenario
from legmotion.simulate import SimulationSettings

#: The shipped hrp2like scenarios whose ``legmotion run`` is a success (docs/simulation.md).
SCENARIOS = ["straight_walking", "cross_legged", "wide_step_turning", "deeply_cross_legged",
             "events_midswing", "turning_150", "wide_step_turning_right", "push_walk",
             "cross_legged_conventional"]

VARIANTS = ["nominal", "servo_3x_softer", "friction_0.6", "bump_5mm", "upper_body_+10%",
            "noise_x2"]


def _settings(variant: str, scenario) -> ClosedLoopSettings:
    sim = SimulationSettings()
    noise: Dict[str, Any] = {}
    if variant == "servo_3x_softer":
        sim = replace(sim, kp=sim.kp / 3.0, kd=sim.kd / 3.0)
    elif variant == "friction_0.6":
        sim = replace(sim, friction=0.6)
    elif variant == "bump_5mm":
        sim = replace(sim, bumps=[bump_under_step(scenario, min(2, len(scenario.footsteps) - 1), 0.005)])
    elif variant == "upper_body_+10%":
        sim = replace(sim, upper_body_mass_scale=1.1)
    elif variant == "noise_x2":
        noise = {k: ([2 * x for x in v] if isinstance(v, list) else 2 * v)
                 for k, v in NOISE_DEFAULTS.items() if k not in ("seed", "encoder_counts")}
        noise["encoder_counts"] = NOISE_DEFAULTS["encoder_counts"] / 2
    elif variant != "nominal":
        raise ValueError(f"variant: unknown {variant!r} ({', '.join(VARIANTS)})")
    return ClosedLoopSettings(simulation=sim, noise=noise)


def measure(scenario_file: str, controller: str = "stabilizer", variant: str = "nominal",
            stabilizer: Optional[Dict[str, Any]] = None) -> Dict[str, Any]:
    """One closed-loop run, its numbers (every length in m)."""
    sc = load_scenario(scenario_file)
    st = _settings(variant, sc)
    st.stabilizer = dict(stabilizer or {})
    r = run_closed_loop(sc, None, controller=controller, settings=st)
    rep = r.report
    tr = rep["closed_loop"]["zmp_tracking"]
    m = rep["simulation"]["metrics"]
    le = rep["closed_loop"]["landing_error"]
    return {"scenario": os.path.splitext(os.path.basename(scenario_file))[0], "variant": variant,
            "controller": controller, "success": r.success,
            "stayed_up": rep["simulation"]["stayed_up"], "rms": tr["rms"], "p99": tr["p99"],
            "max_tilt_deg": m["max_tilt_deg"], "final_waist_drift": m["final_waist_drift"],
            "max_slip": m["max_slip"], "landing_error": le["max_distance"],
            "landing_yaw_deg": le["max_yaw_deg"]}


def _cm(v: Optional[float]) -> str:
    return "-" if v is None else f"{100 * v:.2f}"


def _mm(v: Optional[float]) -> str:
    return "-" if v is None else f"{1000 * v:.1f}"


def row(open_: Dict[str, Any], closed: Dict[str, Any]) -> str:
    def up(r):
        return "yes" if r["stayed_up"] else "**no**"
    return (f"| {open_['scenario']} | {open_['variant']} | {up(open_)} / {up(closed)} | "
            f"{_cm(open_['rms'])} / **{_cm(closed['rms'])}** | {_cm(open_['p99'])} / {_cm(closed['p99'])} | "
            f"{open_['max_tilt_deg']:.2f} / {closed['max_tilt_deg']:.2f} | "
            f"{_mm(open_['final_waist_drift'])} / {_mm(closed['final_waist_drift'])} | "
            f"{_mm(open_['max_slip'])} / {_mm(closed['max_slip'])} | "
            f"{_mm(open_['landing_error'])} / {_mm(closed['landing_error'])} |")


HEADER = ("| scenario | variant | stays up | F/T ZMP - zmp_ref RMS [cm] | p99 [cm] | max tilt [deg] | "
          "final waist drift [mm] | max stance slip [mm] | landing error [mm] |\n"
          "|---|---|---|---|---|---|---|---|---|")


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m legmotion.stabilizer_eval", description=__doc__.split("\n")[0])
    ap.add_argument("scenarios", nargs="*", help="scenario names in scenarios/ (default: the shipped hrp2like ones)")
    ap.add_argument("--robustness", action="store_true", help="also the robustness variants")
    ap.add_argument("--scenario-dir", default=os.path.join(os.getcwd(), "scenarios"))
    ap.add_argument("--json", default=None, help="write every result to this file")
    args = ap.parse_args(argv)
    names = args.scenarios or SCENARIOS
    variants = VARIANTS if args.robustness else ["nominal"]
    print("each cell: open loop / stabilizer\n")
    print(HEADER)
    results = []
    for v in variants:
        for n in names:
            f = os.path.join(args.scenario_dir, n + ".yaml")
            o = measure(f, "pass_through", v)
            c = measure(f, "stabilizer", v)
            results += [o, c]
            print(row(o, c), flush=True)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
