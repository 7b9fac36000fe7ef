"""Push recovery by stepping in the closed loop (docs/push_recovery.md): the settings of the
``stepper`` controller (:class:`legmotion.SteppingController`: the stabilizer and the stepper) and
what it reports."""
from __future__ import annotations

from typing import Any, Dict

#: The stepper's setting names beside StepperSettings' own fields: ``forbid_crossing`` is
#: ``allow_crossing = not forbid_crossing`` (crossing forbidden for comparison, issue 20 item 2).
ALIASES = ("forbid_crossing",)


def stepper_settings(core, overrides: Dict[str, Any]):
    """A ``StepperSettings`` with the defaults of docs/push_recovery.md and ``overrides``
    (``forbid_crossing`` included; unknown names are refused)."""
    st = core.StepperSettings()
    for k, v in overrides.items():
        if k == "forbid_crossing":
            if "allow_crossing" in overrides and bool(overrides["allow_crossing"]) == bool(v):
                raise ValueError("stepper.forbid_crossing: contradicts stepper.allow_crossing")
            st.allow_crossing = not bool(v)
            continue
        if k.startswith("_") or not hasattr(st, k) or callable(getattr(st, k)):
            raise ValueError(f"stepper.{k}: unknown setting")
        setattr(st, k, type(getattr(st, k))(v))
    st.validate()
    return st


def stepping_controller(core, gen, stabilizer: Dict[str, Any], stepper: Dict[str, Any]):
    """The ``stepper`` controller of ``run_closed_loop`` on generator ``gen``."""
    from legmotion.closed_loop import stabilizer_settings
    return core.SteppingController(gen, stabilizer_settings(core, stabilizer), stepper_settings(core, stepper))


def stepping_report(controller, footprints) -> Dict[str, Any]:
    """The report's ``closed_loop.stepper``: settings, what the stepper did, and the realized
    crossing steps (a realized landing on the far side of the standing sole's origin, in its
    frame)."""
    import math

    s = controller.stats
    st = controller.stepper.settings
    settings = {k: getattr(st, k) for k in dir(st) if not k.startswith("_") and not callable(getattr(st, k))}
    crossing = []
    for k, fp in enumerate(footprints):
        if k == 0:
            continue
        prev = footprints[k - 1]  # the sole standing while step k swings
        if prev.get("side") == fp.get("side"):
            continue
        r, o = fp.get("realized"), prev.get("realized")
        if not r or not o:
            continue
        yaw = o.get("yaw", math.radians(o.get("yaw_deg", 0.0)))
        lat = -math.sin(yaw) * (r["x"] - o["x"]) + math.cos(yaw) * (r["y"] - o["y"])  # stance +y
        own = lat if fp["side"] == "left" else -lat  # toward the swing foot's own side
        if own < 0.0:
            crossing.append({"step": k, "side": fp["side"], "lateral_from_stance": own})
    return {"settings": settings,
            "stats": {k: getattr(s, k) for k in ("active_cycles", "landing_changes", "refused", "retimes",
                                                 "clamped_cycles", "crossing_cycles", "crossing_steps",
                                                 "last_crossing_step", "max_stepper_us", "max_predicted_error",
                                                 "cycles_over_100us", "timing_changes")},
            "mean_stepper_us": s.total_stepper_us / s.cycles if s.cycles else None,
            "realized_crossing_steps": crossing,
            "landings": [{"step": fp.get("step"), "side": fp.get("side"), "given": fp.get("given"),
                          "realized": fp.get("realized"), "modified_by": fp.get("modified_by")}
                         for fp in footprints]}
