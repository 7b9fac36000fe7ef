"""The pattern generator inside a MuJoCo control loop, seeing only what a robot's sensors see.

``run_closed_loop(scenario, out_dir)`` (``legmotion simulate SCENARIO --closed-loop --out DIR``)
steps :class:`~legmotion.PatternGenerator` every control period (5 ms) inside a physics simulation
of the robot (the model of :mod:`legmotion.simulate`, 1 ms steps, the documented default contact
and servo parameters), with a pluggable controller between the generator and the servos:

.. code-block:: text

    MuJoCo state at t_k --(sensors: encoders, waist IMU, ankle F/T; noise, bias, quantization)-->
    readings --(one cycle late)--> ControlLoop (C++): BaseEstimator, ContactEstimator,
    Controller --> PatternGenerator.set_corrections --> PatternGenerator.step --> command q_c(t_k+1)
    --> servos (linear interpolation over the five physics steps) --> MuJoCo state at t_k+1

The generator's own state stays the reference: nothing measured resets it. Ground truth (MuJoCo's
body poses, contact forces) is recorded for evaluation only.

The run folder (docs/output-format-closed-loop.md) holds the standard columns of
``shared/spec/output-format.md`` from the generator's output (uncorrected), plus ``cmd_*`` (the
corrected command sent to the servos), ``meas_*`` (sensor readings and the estimates made from
them) and ``gt_*`` (ground truth) columns, and a report with the simulation metrics of
:mod:`legmotion.simulate`. A robot that falls makes the run fail (``success: false``, ``failure``
naming the fall).
"""
from __future__ import annotations

import json
import math
import os
import shutil
import sys
import tempfile
import time as _time
from dataclasses import asdict, dataclass, field
from typing import Any, Dict, List, Optional

import numpy as np

from legmotion.scenario import Scenario, load_scenario
from legmotion.simulate import (SIDES, PhysicsLog, RunTrajectory, SimulationSettings, build_model,
                                initial_state)

__all__ = ["ClosedLoopSettings", "ClosedLoopResult", "run_closed_loop", "noise_settings",
           "NOISE_DEFAULTS", "extra_columns", "stabilizer_settings",
           "zmp_tracking", "landing_error"]

#: Sensor noise defaults (standard deviation per 5 ms sample; docs/simulation.md).
NOISE_DEFAULTS: Dict[str, Any] = {
    "gyro_noise": 0.005, "gyro_bias": [0.002, 0.002, 0.002], "accelerometer_noise": 0.02,
    "force_noise": 0.5, "torque_noise": 0.02, "encoder_counts": 65536.0, "seed": 1}

POSE = ("x", "y", "z", "qx", "qy", "qz", "qw")
_FT_SIGN = -1.0  # MuJoCo's force/torque sensor reads the wrench of the foot on the ankle


@dataclass
class ClosedLoopSettings:
    simulation: SimulationSettings = field(default_factory=SimulationSettings)
    #: Overrides of :data:`NOISE_DEFAULTS`; ``{"enabled": False}`` turns every noise off.
    noise: Dict[str, Any] = field(default_factory=dict)
    #: Contact thresholds of the F/T contact detection [N].
    touchdown_force: float = 50.0
    liftoff_force: float = 20.0
    #: Simulated time [s]; None: the scenario's timeline (plus after_fall after a fall).
    duration: Optional[float] = None
    #: Readings of the robot at rest before t = 0 (the simulation's initial state), through the
    #: same sensor noise, on which the estimator calibrates the gyro bias and the tilt [s].
    calibration_time: float = 5.0
    #: Overrides of the ``StabilizerSettings`` fields (docs/stabilizer.md) for
    #: ``controller="stabilizer"``, e.g. ``{"foot_damping": False}``.
    stabilizer: Dict[str, Any] = field(default_factory=dict)
    #: Overrides of the ``StepperSettings`` fields (docs/push_recovery.md) for
    #: ``controller="stepper"``, e.g. ``{"forbid_crossing": True}`` (legmotion.push_recovery).
    stepper: Dict[str, Any] = field(default_factory=dict)
    #: Pushes (``legmotion.scenario.PushSpec``) applied beside the scenario's own ``pushes:``.
    pushes: List[Any] = field(default_factory=list)


@dataclass
class ClosedLoopResult:
    success: bool
    failure: Optional[str]
    exit_code: int
    out_dir: str
    report: Dict[str, Any]
    columns: Dict[str, np.ndarray]
    simulation: Any  # SimulationResult
    #: footprints.json's entries of the run (given and realized landings, modified_by)
    footprints: List[Dict[str, Any]] = field(default_factory=list)


def noise_settings(core, overrides: Dict[str, Any]):
    """A ``SensorNoiseSettings`` from :data:`NOISE_DEFAULTS` and ``overrides``."""
    values = dict(NOISE_DEFAULTS)
    enabled = overrides.get("enabled", True)
    for k, v in overrides.items():
        if k == "enabled":
            continue
        if k not in values:
            raise ValueError(f"noise.{k}: unknown (known: {', '.join(sorted(values))}, enabled)")
        values[k] = v
    if not enabled:
        return core.SensorNoiseSettings.none()
    s = core.SensorNoiseSettings()
    for k, v in values.items():
        setattr(s, k, np.asarray(v, dtype=float) if k == "gyro_bias" else
                (int(v) if k == "seed" else float(v)))
    s.validate()
    return s


def stabilizer_settings(core, overrides: Dict[str, Any]):
    """A ``StabilizerSettings`` with the defaults of docs/stabilizer.md and ``overrides``
    (unknown names are refused)."""
    st = core.StabilizerSettings()
    for k, v in overrides.items():
        if k.startswith("_") or not hasattr(st, k):
            raise ValueError(f"stabilizer.{k}: unknown setting")
        setattr(st, k, type(getattr(st, k))(v))
    st.validate()
    return st


def _settings_dict(st) -> Dict[str, Any]:
    return {k: getattr(st, k) for k in dir(st) if not k.startswith("_") and not callable(getattr(st, k))}


def extra_columns(joint_names) -> List[str]:
    """The closed-loop columns after the standard ones (docs/output-format-closed-loop.md)."""
    cols = [f"cmd_q_{j}" for j in joint_names]
    for p in ("waist", "lsole", "rsole"):
        cols += [f"cmd_{p}_{s}" for s in POSE]
    cols += ["cmd_waist_offset_x", "cmd_waist_offset_y", "cmd_waist_offset_z",
             "cmd_support_tilt_roll", "cmd_support_tilt_pitch",
             "cmd_other_sole_offset_x", "cmd_other_sole_offset_y", "cmd_other_sole_offset_z",
             "cmd_other_sole_tilt_roll", "cmd_other_sole_tilt_pitch",
             "cmd_min_distance", "cmd_qp_status"]
    cols += [f"meas_q_{j}" for j in joint_names]
    cols += ["meas_gyro_x", "meas_gyro_y", "meas_gyro_z", "meas_acc_x", "meas_acc_y", "meas_acc_z"]
    for f in ("lft", "rft"):
        cols += [f"meas_{f}_{a}" for a in ("fx", "fy", "fz", "tx", "ty", "tz")]
    cols += [f"meas_base_{s}" for s in ("qx", "qy", "qz", "qw")]
    cols += ["meas_tilt_deg", "meas_gyro_bias_x", "meas_gyro_bias_y", "meas_gyro_bias_z",
             "meas_lcop_x", "meas_lcop_y", "meas_rcop_x", "meas_rcop_y", "meas_zmp_x", "meas_zmp_y",
             "meas_contact_left", "meas_contact_right"]
    cols += [f"gt_q_{j}" for j in joint_names]
    for p in ("waist", "lsole", "rsole"):
        cols += [f"gt_{p}_{s}" for s in POSE]
    cols += ["gt_tilt_deg", "gt_lforce_x", "gt_lforce_y", "gt_lforce_z",
             "gt_rforce_x", "gt_rforce_y", "gt_rforce_z", "gt_lcop_x", "gt_lcop_y",
             "gt_rcop_x", "gt_rcop_y", "gt_zmp_x", "gt_zmp_y"]
    return cols


def _core():
    from legmotion import _core as core
    return core


def _quat_xyzw_to_R(q: np.ndarray) -> np.ndarray:
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _tilt_between_deg(q_est: np.ndarray, q_true: np.ndarray) -> np.ndarray:
    """Angle between the world vertical seen in two orientation estimates (N, 4 xyzw) [deg]."""
    out = np.empty(len(q_est))
    for i, (a, b) in enumerate(zip(q_est, q_true)):
        za = _quat_xyzw_to_R(a)[2, :]  # world z in body axes = row 2
        zb = _quat_xyzw_to_R(b)[2, :]
        out[i] = math.degrees(math.acos(max(-1.0, min(1.0, float(za @ zb)))))
    return out


def _write_folder(out_dir: str, files: Dict[str, Any], figures_fn=None) -> List[str]:
    """Writes the run folder complete or not at all: a temporary folder beside ``out_dir``,
    moved into place at the end (the previous folder, if any, is replaced)."""
    out_dir = os.path.abspath(out_dir)
    parent = os.path.dirname(out_dir)
    os.makedirs(parent, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="." + os.path.basename(out_dir) + ".", suffix=".tmp", dir=parent)
    try:
        for name, data in files.items():
            with open(os.path.join(tmp, name), "w") as f:
                f.write(data)
        if figures_fn is not None:
            figures_fn(tmp)
        os.chmod(tmp, 0o777 & ~_umask())
        old = None
        if os.path.exists(out_dir):
            old = tempfile.mkdtemp(prefix="." + os.path.basename(out_dir) + ".", suffix=".old",
                                   dir=parent)
            os.rmdir(old)
            os.replace(out_dir, old)
        os.replace(tmp, out_dir)
        if old:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return [os.path.join(out_dir, n) for n in files]


def _umask() -> int:
    m = os.umask(0)
    os.umask(m)
    return m


def run_closed_loop(scenario, out_dir: Optional[str] = None, controller=None,
                    settings: Optional[ClosedLoopSettings] = None, progress: bool = False,
                    figures: bool = False) -> ClosedLoopResult:
    """Runs ``scenario`` (a :class:`Scenario` or a scenario file) closed loop and, when
    ``out_dir`` is given, writes the run folder. ``controller``: a ``legmotion.Controller``
    (C++ or a Python subclass), ``"pass_through"`` (None), ``"stabilizer"`` (the
    :class:`legmotion.Stabilizer` of docs/stabilizer.md with ``settings.stabilizer``), or a
    callable that takes the ``PatternGenerator`` and returns a controller."""
    from legmotion import run as runmod
    import mujoco

    core = _core()
    settings = settings or ClosedLoopSettings()
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    prep = runmod.prepare_run(scenario)
    sc, gen, info = prep.scenario, prep.generator, prep.robot_info
    names = list(info["joint_names"])
    ss = SimulationSettings(**asdict(settings.simulation))
    sim = build_model(info["urdf"], names, dict(info["sole_frames"]), info["sole_polygon"],
                      info.get("root_link", "WAIST_LINK"), ss, sole_polygons=info.get("sole_polygons"),
                      locked_joints=info.get("locked_joints"))
    m = sim.model
    d = mujoco.MjData(m)
    dt = sc.control_period
    sub = int(round(dt / ss.timestep))
    if abs(sub * ss.timestep - dt) > 1e-9 or sub < 1:
        raise ValueError(f"simulation.timestep: the control period {dt} s must be a multiple of it")

    cls = core.ControlLoopSettings()
    cs = core.ContactSettings()
    cs.sensor_in_sole = np.asarray(sim.ft_in_sole["left"], dtype=float)
    cs.touchdown_force = settings.touchdown_force
    cs.liftoff_force = settings.liftoff_force
    cls.contact = cs
    if controller is None or controller == "pass_through":
        controller = core.PassThroughController()
    elif controller == "stabilizer":
        controller = core.Stabilizer(gen, stabilizer_settings(core, settings.stabilizer))
    elif controller == "stepper":  # the stabilizer and the stepper (docs/push_recovery.md)
        from legmotion.push_recovery import stepping_controller
        controller = stepping_controller(core, gen, settings.stabilizer, settings.stepper)
    elif isinstance(controller, str):
        raise ValueError(f"controller: unknown {controller!r} (pass_through, stabilizer, stepper)")
    elif callable(controller) and not isinstance(controller, core.Controller):
        controller = controller(gen)
    loop = core.ControlLoop(gen, cls, controller)
    sensor_model = core.SensorModel(noise_settings(core, settings.noise))

    out0 = gen.output()
    waist0 = _pose7(np.asarray(out0.waist))
    initial_state(sim, d, waist0, np.asarray(out0.q))
    end_time = sc.end_time if settings.duration is None else min(sc.end_time, settings.duration)
    max_cycles = int(math.ceil(end_time / dt + 1e-9))
    steps = max_cycles * sub
    log = PhysicsLog(sim, steps, 0.0)
    log.z0 = float(waist0[2])
    log.record(d, 0)

    N = max_cycles + 1
    rec = runmod._Recorder([f.side for f in sc.footsteps])
    rec.add(out0)
    cmd_q = np.empty((N, 12))
    cmd_H = np.empty((N, 3, 4, 4))
    cmd_corr = np.zeros((N, 10))
    cmd_md = np.empty(N)
    cmd_status: List[str] = []
    meas_q = np.empty((N, 12))
    meas_imu = np.empty((N, 6))
    meas_ft = np.empty((N, 12))
    est = np.full((N, 4 + 1 + 3 + 4 + 2 + 2), np.nan)
    gt_q = np.empty((N, 12))
    loop_us = np.full((N, 4), np.nan)
    touchdowns: List[Dict[str, Any]] = []

    gyro_a, acc_a = sim.gyro_adr, sim.accelerometer_adr
    fa = {s: sim.ft_force_adr[s] for s in SIDES}
    ta = {s: sim.ft_torque_adr[s] for s in SIDES}

    def readings(t: float, acc_sd: np.ndarray):
        q = d.qpos[sim.qpos_index].copy()
        ftl = _FT_SIGN * np.concatenate([acc_sd[fa["left"]:fa["left"] + 3],
                                         acc_sd[ta["left"]:ta["left"] + 3]])
        ftr = _FT_SIGN * np.concatenate([acc_sd[fa["right"]:fa["right"] + 3],
                                         acc_sd[ta["right"]:ta["right"] + 3]])
        truth = core.Sensors(t, q, acc_sd[gyro_a:gyro_a + 3], acc_sd[acc_a:acc_a + 3], ftl, ftr)
        return sensor_model.apply(truth), q

    def store_measurement(i: int, r, q_true) -> None:
        meas_q[i] = r.q
        meas_imu[i, 0:3] = r.gyro
        meas_imu[i, 3:6] = r.accelerometer
        meas_ft[i, 0:6] = r.ft_left
        meas_ft[i, 6:12] = r.ft_right
        gt_q[i] = q_true

    def store_estimate(i: int, e) -> None:
        c = e.contacts
        cop = c.cop_in_sole
        est[i] = np.concatenate([e.base_orientation, [math.degrees(e.base_tilt)], e.gyro_bias,
                                 cop[0], cop[1], c.zmp, np.asarray(c.contact, dtype=float)])
        for side_i, side in enumerate(SIDES):
            if c.touchdown[side_i]:
                touchdowns.append({"foot": side, "event": "touchdown", "time": float(e.t)})
            if c.liftoff[side_i]:
                touchdowns.append({"foot": side, "event": "liftoff", "time": float(e.t)})

    def store_command(i: int, cmd) -> None:
        cmd_q[i] = cmd.q
        cmd_H[i, 0] = cmd.waist
        cmd_H[i, 1] = cmd.left_sole
        cmd_H[i, 2] = cmd.right_sole
        a = cmd.applied
        cmd_corr[i] = np.concatenate([a.waist_offset, a.support_tilt, a.other_sole_offset,
                                      a.other_sole_tilt])
        cmd_md[i] = cmd.min_distance
        cmd_status.append(cmd.qp_status)

    # At t = 0 the robot is at rest (the initial state has zero velocity): the IMU reads gravity
    # alone. (MuJoCo's accelerations at the first instant, before the contacts have built up,
    # are an artefact of starting the contacts at zero penetration.)
    sd0 = d.sensordata.copy()
    sd0[gyro_a:gyro_a + 3] = 0.0
    sd0[acc_a:acc_a + 3] = np.asarray(out0.waist)[:3, :3].T @ np.array([0.0, 0.0, 9.81])
    # The robot stood still before t = 0: the estimator calibrates on readings of that rest.
    n_cal = int(round(settings.calibration_time / dt))
    for k in range(n_cal):
        rest = core.Sensors(-(n_cal - k) * dt, np.asarray(out0.q), sd0[gyro_a:gyro_a + 3],
                            sd0[acc_a:acc_a + 3], np.zeros(6), np.zeros(6))
        loop.calibrate(sensor_model.apply(rest))
    r0, q0_true = readings(0.0, sd0)
    store_measurement(0, r0, q0_true)
    store_command(0, gen.command())
    cmd_status[0] = "ok"
    reading = r0
    ratio = ss.kd / ss.kp
    act = sim.actuator_index
    q_prev = np.asarray(out0.q, dtype=float).copy()
    v_prev = np.zeros(12)
    pending = list(sc.events)
    pushes = sorted(list(sc.pushes) + list(settings.pushes), key=lambda p: p.time)
    push_log = [{"time": p.time, "fx": p.fx, "fy": p.fy, "duration": p.duration,
                 "impulse": [p.fx * p.duration, p.fy * p.duration], "applied_impulse": [0.0, 0.0],
                 "angular_impulse_about_com": [0.0, 0.0, 0.0], "physics_steps": 0} for p in pushes]
    event_log: List[Dict[str, Any]] = []
    failure: Optional[str] = None
    stop_step: Optional[int] = None
    kk = 0
    i = 0
    wall = _time.perf_counter()
    cpu = _time.process_time()
    sd_acc = np.zeros(m.nsensordata)
    v6 = np.zeros(6)
    v_imu = np.zeros(3)  # the IMU's world velocity at the last reading (at rest at t = 0)
    g_up = np.array([0.0, 0.0, 9.81])
    while i < max_cycles:
        if gen.finished() or gen.failure():
            break
        t_next = (i + 1) * dt
        this_cycle = []
        while pending and pending[0].time <= t_next + 1e-9:
            ev = pending.pop(0)
            status = gen.change_footstep(ev.step, core.Pose2(ev.x, ev.y, ev.yaw))
            entry = {"time": ev.time, "step": ev.step, "x": ev.x, "y": ev.y, "yaw_deg": ev.yaw_deg,
                     "applied_at": t_next,
                     "status": runmod._CHANGE_NAMES.get(runmod._enum_name(status),
                                                        runmod._enum_name(status).lower())}
            event_log.append(entry)
            this_cycle.append(entry)
        t_before = rec.rows["t"][-1]
        cmd = loop.cycle(reading)
        store_estimate(i, loop.state())  # the estimate of the readings at t_i
        tm = loop.times()
        loop_us[i + 1] = [tm.estimation, tm.controller, tm.generator, tm.total]
        out = gen.output()
        if float(out.t) <= t_before + 1e-12:
            failure = failure or f"the generator did not advance past t = {t_before:.3f} s"
            break
        for entry in this_cycle:
            entry["applied_at"] = float(out.t)
        i += 1
        rec.add(out)
        store_command(i, cmd)
        q_next = np.array(cmd.q)
        v_next = np.array(cmd.qdot)
        sd_acc[:] = 0.0
        for j in range(1, sub + 1):
            a = j / sub
            d.ctrl[act] = q_prev + a * (q_next - q_prev) + ratio * (v_prev + a * (v_next - v_prev))
            if pushes:
                _apply_pushes(pushes, push_log, d, sim.root_body, kk * ss.timestep, ss.timestep)
            mujoco.mj_step(m, d)
            kk += 1
            log.record(d, kk)
            sd_acc += d.sensordata
            if log.check_fall(kk):
                stop_step = kk + int(round(ss.after_fall / ss.timestep))
        q_prev, v_prev = q_next, v_next
        sd_acc /= sub
        # The accelerometer as an IMU's delta-velocity output: the change of the IMU's velocity
        # over the cycle. (MuJoCo's accelerometer sensor reads the explicit acceleration of
        # mj_forward, which the implicit integrator does not follow under the stiff servo
        # damping: its cycle average differs from the motion by up to 0.6 m/s^2 over 0.5 s.)
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_SITE, sim.imu_site, v6, 0)
        a_world = (v6[3:6] - v_imu) / dt
        v_imu[:] = v6[3:6]
        sd_acc[acc_a:acc_a + 3] = d.site_xmat[sim.imu_site].reshape(3, 3).T @ (a_world + g_up)
        reading, q_true = readings(float(out.t), sd_acc)
        store_measurement(i, reading, q_true)
        if progress and sys.stderr.isatty() and i % 100 == 0:
            sys.stderr.write(f"\r  closed loop t = {float(out.t):.2f} / {end_time:.2f} s")
        if stop_step is not None and kk >= stop_step:
            break
    store_estimate(i, loop.estimate(reading))
    wall = _time.perf_counter() - wall
    cpu = _time.process_time() - cpu
    if progress and sys.stderr.isatty():
        sys.stderr.write("\n")
    n = i + 1
    for ev in pending:
        event_log.append({"time": ev.time, "step": ev.step, "x": ev.x, "y": ev.y,
                          "yaw_deg": ev.yaw_deg, "applied_at": None, "status": "not_reached"})

    data = rec.arrays()
    if failure is None and log.fall_time is not None:
        failure = f"the robot fell at t = {log.fall_time:.3f} s: {log.fall_reason}"
    if failure is None and gen.failure():
        failure = " ".join(str(gen.failure()).split())
    if failure is None and not gen.finished():
        failure = "the walk stopped before the end of its timeline"
    if failure is None and int(gen.steps_completed()) != len(sc.footsteps):
        failure = f"only {gen.steps_completed()} of {len(sc.footsteps)} footsteps were completed"

    # Standard columns (the generator's output), as legmotion run writes them.
    mb = prep.multibody
    zmp = np.asarray(gen.checks().zmp())  # the in-process multi-body ZMP, as legmotion run writes it
    if zmp.shape != (n, 2):
        zmp = mb.zmp(data["t"], data["waist"], data["q"].reshape(n, -1)).zmp
    cols = runmod._build_columns(data, zmp, names)
    sim_res = log.result(_trajectory(data, info, names, prep, zmp), kk + 1)

    # Extra columns.
    from legmotion.multibody_zmp import quaternions_from_rotations
    ext: Dict[str, np.ndarray] = {}
    for j, nm in enumerate(names):
        ext[f"cmd_q_{nm}"] = cmd_q[:n, j]
    for b, p in enumerate(("waist", "lsole", "rsole")):
        H = cmd_H[:n, b]
        pose = np.concatenate([H[:, :3, 3], quaternions_from_rotations(H[:, :3, :3])], axis=1)
        for c, s in enumerate(POSE):
            ext[f"cmd_{p}_{s}"] = pose[:, c]
    for c, nm in enumerate(("waist_offset_x", "waist_offset_y", "waist_offset_z",
                            "support_tilt_roll", "support_tilt_pitch", "other_sole_offset_x",
                            "other_sole_offset_y", "other_sole_offset_z", "other_sole_tilt_roll",
                            "other_sole_tilt_pitch")):
        ext[f"cmd_{nm}"] = cmd_corr[:n, c]
    ext["cmd_min_distance"] = cmd_md[:n]
    ext["cmd_qp_status"] = np.array(cmd_status[:n], dtype=object)
    for j, nm in enumerate(names):
        ext[f"meas_q_{nm}"] = meas_q[:n, j]
    for c, nm in enumerate(("gyro_x", "gyro_y", "gyro_z", "acc_x", "acc_y", "acc_z")):
        ext[f"meas_{nm}"] = meas_imu[:n, c]
    for f, off in (("lft", 0), ("rft", 6)):
        for c, a in enumerate(("fx", "fy", "fz", "tx", "ty", "tz")):
            ext[f"meas_{f}_{a}"] = meas_ft[:n, off + c]
    est_names = ["base_qx", "base_qy", "base_qz", "base_qw", "tilt_deg", "gyro_bias_x",
                 "gyro_bias_y", "gyro_bias_z", "lcop_x", "lcop_y", "rcop_x", "rcop_y", "zmp_x",
                 "zmp_y", "contact_left", "contact_right"]
    for c, nm in enumerate(est_names):
        ext[f"meas_{nm}"] = est[:n, c]
    for j, nm in enumerate(names):
        ext[f"gt_q_{nm}"] = gt_q[:n, j]
    # Ground truth at the control times (the physics step ending each cycle) and contact
    # forces averaged over each cycle, the window the F/T readings average.
    kidx = np.minimum(np.arange(n) * sub, kk)
    for p, arr in (("waist", log.waist), ("lsole", log.soles["left"]), ("rsole", log.soles["right"])):
        for c, s in enumerate(POSE):
            ext[f"gt_{p}_{s}"] = arr[kidx, c]
    ext["gt_tilt_deg"] = log.tilt[kidx]
    gt = _cycle_contacts(log, n, sub, kk)
    for c, nm in enumerate(("lforce_x", "lforce_y", "lforce_z", "rforce_x", "rforce_y", "rforce_z",
                            "lcop_x", "lcop_y", "rcop_x", "rcop_y", "zmp_x", "zmp_y")):
        ext[f"gt_{nm}"] = gt[:, c]
    cols.update(ext)

    footprints, fp_warnings = runmod._footprints(prep, event_log)
    metrics = runmod._metrics(data, cols, mb.velocity_limits, None, zmp, footprints, names)
    tilt_err = _tilt_between_deg(est[:n, 0:4], np.column_stack(
        [ext[f"gt_waist_{s}"] for s in ("qx", "qy", "qz", "qw")]))
    ft_zmp_err = _ft_zmp_error(cols, n, sim.ft_in_sole["left"])
    stab = (controller if isinstance(controller, core.Stabilizer) else
            controller.stabilizer if isinstance(controller, core.SteppingController) else None)
    stepper_report = None
    if isinstance(controller, core.SteppingController):
        from legmotion.push_recovery import stepping_report
        stepper_report = stepping_report(controller, footprints)
    closed = {
        "controller": controller.name(),
        "stabilizer": _settings_dict(controller.settings) if isinstance(controller, core.Stabilizer) else
        (_settings_dict(controller.stabilizer.settings) if isinstance(controller, core.SteppingController) else None),
        # the stabilizer's admittance-gain scale and the stance-leg compliance it measured, at the end
        "stabilizer_gain_scale": (float(stab.state.gain_scale) if stab is not None else None),
        "stabilizer_compliance": (float(stab.state.compliance) if stab is not None else None),
        "stepper": stepper_report,
        "noise": ({"enabled": False} if settings.noise.get("enabled", True) is False else
                  {**NOISE_DEFAULTS, **settings.noise}),
        "sensor_delay_cycles": 1,
        "calibration_time_s": settings.calibration_time,
        "contact_thresholds": {"touchdown_force": settings.touchdown_force,
                               "liftoff_force": settings.liftoff_force},
        "ft_sensor_in_sole": [float(v) for v in sim.ft_in_sole["left"]],
        "wall_time_s": wall,
        "cpu_time_s": cpu,
        "real_time_factor": (float(data["t"][-1]) / wall) if wall > 0 else None,
        # simulated time / CPU time of this process: the speed on an idle core (the wall-time
        # factor also counts the time other processes held the CPU)
        "real_time_factor_cpu": (float(data["t"][-1]) / cpu) if cpu > 0 else None,
        "loop_time_us": {k: _stats(loop_us[1:n, c]) for c, k in enumerate(
            ("estimation", "controller", "generator", "total"))},
        "estimator_tilt_error_deg": _stats(tilt_err),
        "ft_zmp_error_m": _stats(ft_zmp_err),
        "max_command_deviation_rad": float(np.max(np.abs(cmd_q[:n] - data["q"].reshape(n, -1)))),
        "min_command_distance": float(np.nanmin(cmd_md[:n])),
        "zmp_tracking": zmp_tracking(cols, sc),
        "contact_events": touchdowns,
        "touchdown_timing": _touchdown_timing(touchdowns, data, sc),
        "landing_error": landing_error(cols, footprints, sc),
        "pushes": push_log,
    }
    # The verdict: the generator's in-process checks (output-format.md), the fall as a stop.
    from legmotion.recorder import _verdict
    verdict = _verdict(gen.checks(), gen, failure, sc.expect_collision)
    success, failure = verdict["success"], verdict["failure"]
    robot = {k: info[k] for k in ("name", "urdf", "root_link", "joint_names", "locked_joints",
                                  "sole_frames", "sole_polygon", "collision_spheres",
                                  "collision_pairs") if k in info}
    robot["safety_distance"] = float(sc.generator.safety_distance)
    robot["mass"] = mb.mass
    report: Dict[str, Any] = {
        "scenario": sc.name, "success": success, "failure": failure,
        "steps_completed": int(gen.steps_completed()), "steps": len(sc.footsteps),
        "robot": robot,
        "qp": {"variables": int(gen.qp_variables()),
               "equality_constraints": int(gen.qp_equalities()),
               "inequality_constraints": int(gen.qp_inequalities())},
        "checks": {c["name"]: {k: v for k, v in c.items() if k != "name"} for c in verdict["checks"]},
        "metrics": metrics, "events": event_log,
        "timeline": {"control_period": dt, "end_time": sc.end_time,
                     "duration": float(data["t"][-1]), "rows": n},
        "settings": prep.settings_used,
        "start": {s: runmod._pose_dict(p) for s, p in prep.start.items()},
        "scenario_file": sc.source, "input": sc.to_dict(),
        "mode": "closed_loop",
        "simulation": {"stayed_up": sim_res.stayed_up, "fall_time": sim_res.fall_time,
                       "fall_reason": sim_res.fall_reason, "metrics": sim_res.metrics,
                       "settings": asdict(ss)},
        "closed_loop": closed,
        "warnings": fp_warnings,
    }
    if out_dir is not None:
        header = runmod.trajectory_columns(names) + extra_columns(names)
        files = {runmod.TRAJECTORY_FILE: runmod._format_csv(cols, header),
                 runmod.FOOTPRINTS_FILE: runmod._dump_json(footprints)}

        def draw(folder):
            if not figures:
                return
            from legmotion import figures as figs
            try:
                paths, errors = figs.write_figures(folder, cols, report, footprints,
                                                   velocity_limits=mb.velocity_limits)
                report["figures"] = [os.path.relpath(p, folder) for p in paths]
                report["warnings"] += errors
            except Exception as e:  # noqa: BLE001
                report["warnings"].append(f"figures: {e}")
            with open(os.path.join(folder, runmod.REPORT_FILE), "w") as f:
                f.write(runmod._dump_json(report))

        files[runmod.REPORT_FILE] = runmod._dump_json(report)
        _write_folder(out_dir, files, draw)
    return ClosedLoopResult(success=success, failure=failure, exit_code=0 if success else 1,
                            out_dir=os.path.abspath(out_dir) if out_dir else "", report=report,
                            columns=cols, simulation=sim_res, footprints=footprints)


def _pose7(H: np.ndarray) -> np.ndarray:
    from legmotion.multibody_zmp import quaternions_from_rotations
    return np.concatenate([H[:3, 3], quaternions_from_rotations(H[None, :3, :3])[0]])


def _trajectory(data, info, names, prep, zmp=None) -> RunTrajectory:
    from legmotion.multibody_zmp import quaternions_from_rotations
    n = len(data["t"])

    def pose(key):
        H = np.asarray(data[key]).reshape(n, 4, 4)
        return np.concatenate([H[:, :3, 3], quaternions_from_rotations(H[:, :3, :3])], axis=1)

    return RunTrajectory(
        t=np.asarray(data["t"], dtype=float), q=data["q"].reshape(n, -1),
        qdot=data["qdot"].reshape(n, -1), waist=pose("waist"),
        soles={"left": pose("lsole"), "right": pose("rsole")}, support=list(data["support"]),
        zmp=zmp if zmp is not None else np.full((n, 2), np.nan),
        zmp_ref=np.asarray(data["zmp_ref"]).reshape(n, 2), joint_names=list(names),
        urdf=info["urdf"], sole_frames=dict(info["sole_frames"]),
        sole_polygon=np.asarray(info["sole_polygon"], dtype=float),
        root_link=info.get("root_link", "WAIST_LINK"))


def _cycle_contacts(log: PhysicsLog, n: int, sub: int, kk: int) -> np.ndarray:
    """Per row: contact forces per foot (world), CoP per foot in its sole frame and the ZMP
    (world), from the contact points, averaged over the physics steps of the cycle ending at the
    row (the same steps the F/T readings average)."""
    out = np.zeros((n, 12))  # CoP 0 without contact; the ZMP keeps its last value (0 before any)
    for i in range(n):
        if i > 0:
            out[i, 10:12] = out[i - 1, 10:12]
        a, b = (max(1, (i - 1) * sub + 1), min(i * sub, kk)) if i > 0 else (0, 0)
        if b < a:
            continue
        sl = slice(a, b + 1)
        mom_all, fz_all = np.zeros(2), 0.0
        for c, side in enumerate(SIDES):
            F = log.force[side][sl].mean(axis=0)
            M = log.moment[side][sl].mean(axis=0)
            out[i, 3 * c:3 * c + 3] = F
            if F[2] > 1e-6:
                p = M / F[2]  # world CoP
                S = log.soles[side][b]
                R = _quat_xyzw_to_R(S[3:7])
                local = R.T @ (np.array([p[0], p[1], 0.0]) - S[0:3])
                out[i, 6 + 2 * c:8 + 2 * c] = local[0:2]
            mom_all += M
            fz_all += F[2]
        if fz_all > 1e-6:
            out[i, 10:12] = mom_all / fz_all
    return out


def _ft_zmp_error(cols, n: int, sensor_in_sole) -> np.ndarray:
    """|F/T ZMP - contact ZMP| per row [m]: the F/T readings of both feet combined by their
    moments (every foot that carries any load), placed on the ground-truth soles, so that the
    difference is that of the sensing, not of where the generator believes the feet are."""
    s = np.asarray(sensor_in_sole, dtype=float)
    err = np.full(n, np.nan)
    for i in range(1, n):
        num, den = np.zeros(2), 0.0
        for f, p in (("l", "lsole"), ("r", "rsole")):
            F = np.array([cols[f"meas_{f}ft_{a}"][i] for a in ("fx", "fy", "fz")])
            T = np.array([cols[f"meas_{f}ft_{a}"][i] for a in ("tx", "ty", "tz")])
            if F[2] <= 0.0:
                continue
            # f_z p (sole frame, p on the sole plane): contact_estimator.hpp
            fp = np.array([s[0] * F[2] - (T[1] + s[2] * F[0]), s[1] * F[2] + (T[0] - s[2] * F[1]), 0.0])
            S = np.array([cols[f"gt_{p}_{a}"][i] for a in POSE])
            R = _quat_xyzw_to_R(S[3:7])
            fzw = (R @ F)[2]
            num += (R @ fp)[0:2] * fzw / F[2] + S[0:2] * fzw
            den += fzw
        if den > 20.0 and np.isfinite(cols["gt_zmp_x"][i]):
            err[i] = float(np.hypot(num[0] / den - cols["gt_zmp_x"][i],
                                    num[1] / den - cols["gt_zmp_y"][i]))
    return err


def zmp_tracking(cols, scenario) -> Dict[str, Any]:
    """The ZMP from the F/T sensors (``meas_zmp``, averaged over each 5 ms cycle) against the
    generator's ``zmp_ref``, from the first lift-off to 0.5 s after the last touch-down (or the
    end of the run), no window left out: RMS and p99 [m] (the metric of issue 18)."""
    t = np.asarray(cols["t"], dtype=float)
    if not scenario.footsteps:
        return {"rms": None, "p99": None, "max": None, "from": None, "to": None, "samples": 0}
    t0 = scenario.step_start(0)
    t1 = scenario.landing_time(len(scenario.footsteps) - 1) + 0.5
    sel = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
    err = np.hypot(cols["meas_zmp_x"][sel] - cols["zmp_ref_x"][sel],
                   cols["meas_zmp_y"][sel] - cols["zmp_ref_y"][sel])
    if err.size == 0:
        return {"rms": None, "p99": None, "max": None, "from": t0, "to": t1, "samples": 0}
    return {"rms": float(np.sqrt(np.mean(err ** 2))), "p99": float(np.percentile(err, 99)),
            "max": float(np.max(err)), "from": t0, "to": t1, "samples": int(err.size)}


def _apply_pushes(pushes, log, d, root: int, t: float, dt: float) -> None:
    """Sets the root body's applied wrench for the physics step starting at ``t``: the sum of
    the pushes active then, a horizontal force at the waist link's origin (MuJoCo applies
    ``xfrc_applied`` at the body's centre of mass, hence the moment of the offset), and adds the
    step's linear impulse and its angular impulse about the robot's centre of mass to ``log``."""
    F = np.zeros(3)
    for p, entry in zip(pushes, log):
        if p.time - 1e-9 <= t < p.time + p.duration - 1e-9:
            f = np.array([p.fx, p.fy, 0.0])
            F += f
            entry["physics_steps"] += 1
            entry["applied_impulse"][0] += p.fx * dt
            entry["applied_impulse"][1] += p.fy * dt
            r = d.xpos[root] - d.subtree_com[0]  # waist origin relative to the whole COM
            L = np.cross(r, f) * dt
            for c in range(3):
                entry["angular_impulse_about_com"][c] += float(L[c])
    if not F.any():  # no push active: skip the cross products (most of the walk's physics steps)
        d.xfrc_applied[root, :] = 0.0
        return
    d.xfrc_applied[root, 0:3] = F
    d.xfrc_applied[root, 3:6] = np.cross(d.xpos[root] - d.xipos[root], F)


def landing_error(cols, footprints, scenario) -> Dict[str, Any]:
    """Where each simulated sole stands against its realized footprint (``footprints.json``):
    the ground-truth sole at the end of the double support after its landing, horizontal
    distance [m] and yaw [deg]; the largest of each (None when no step landed)."""
    t = np.asarray(cols["t"], dtype=float)
    per, dmax, ymax = [], None, None
    for fp in footprints:
        i = int(fp["step"])
        if not fp.get("landed") or i >= len(scenario.footsteps):
            continue
        st = scenario.footsteps[i]
        te = scenario.landing_time(i) + st.double_support
        k = int(np.argmin(np.abs(t - te)))
        if abs(t[k] - te) > 0.01:
            continue
        p = "lsole" if fp["side"] == "left" else "rsole"
        q = np.array([cols[f"gt_{p}_{a}"][k] for a in ("qx", "qy", "qz", "qw")], dtype=float)
        R = _quat_xyzw_to_R(q)
        yaw = math.degrees(math.atan2(R[1, 0], R[0, 0]))
        rz = fp["realized"]
        d = float(math.hypot(cols[f"gt_{p}_x"][k] - rz["x"], cols[f"gt_{p}_y"][k] - rz["y"]))
        dy = float(abs((yaw - rz["yaw_deg"] + 180.0) % 360.0 - 180.0))
        per.append({"step": i, "distance": d, "yaw_deg": dy})
        dmax = d if dmax is None else max(dmax, d)
        ymax = dy if ymax is None else max(ymax, dy)
    return {"max_distance": dmax, "max_yaw_deg": ymax, "steps": per}


def _stats(x) -> Dict[str, Optional[float]]:
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return {"median": None, "rms": None, "p99": None, "max": None}
    return {"median": float(np.median(x)), "rms": float(np.sqrt(np.mean(x ** 2))),
            "p99": float(np.percentile(x, 99)), "max": float(np.max(x))}


def _touchdown_timing(events, data, sc) -> List[Dict[str, Any]]:
    """For every footstep: the planned landing time and the touch-down the F/T sensors detected
    for that foot nearest to it (negative: early)."""
    out = []
    for i, st in enumerate(sc.footsteps):
        planned = sc.landing_time(i)
        cands = [e["time"] for e in events if e["foot"] == st.side and e["event"] == "touchdown"
                 and abs(e["time"] - planned) < 0.5 * (st.single_support + st.double_support)]
        det = min(cands, key=lambda t: abs(t - planned)) if cands else None
        out.append({"step": i, "foot": st.side, "planned": planned, "detected": det,
                    "early_by": (planned - det) if det is not None else None})
    return out


def bump_under_step(scenario: Scenario, step: int, height: float = 0.005,
                    margin: float = 0.02) -> Dict[str, float]:
    """A rigid box ``height`` [m] tall under footstep ``step``'s landing (as given): the sole
    outline grown by ``margin`` on every side (a :class:`SimulationSettings` ``bumps`` entry)."""
    from legmotion.robot_config import load_robot_config

    if not 0 <= step < len(scenario.footsteps):
        raise ValueError(f"bump: no footstep {step} (the scenario has {len(scenario.footsteps)})")
    if not (math.isfinite(height) and 0 < height <= 0.05):
        raise ValueError(f"bump: height must be in (0, 0.05] m, got {height}")
    _, info = load_robot_config(scenario.robot)
    poly = np.asarray(info["sole_polygon"], dtype=float)
    lo, hi = poly.min(axis=0), poly.max(axis=0)
    c = (lo + hi) / 2
    st = scenario.footsteps[step]
    cy, sy = math.cos(st.yaw), math.sin(st.yaw)
    return {"x": st.x + cy * c[0] - sy * c[1], "y": st.y + sy * c[0] + cy * c[1],
            "yaw_deg": math.degrees(st.yaw), "length": float(hi[0] - lo[0] + 2 * margin),
            "width": float(hi[1] - lo[1] + 2 * margin), "height": float(height)}
