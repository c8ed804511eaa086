"""The MuJoCo simulation loop: :func:`run_loop` (no files) and :func:`simulate` (the folder).

Every control period dt the controller (one of getup's, on the run's nominal model,
unchanged) gets the state and foot reaction its :class:`~getup.sim.mujoco.sensors.Sensors`
give, and its torque is held over the period's MuJoCo sub-steps
(:class:`~getup.sim.mujoco.engine.MjPlant`). Falls are judged from the foot's motion
(:mod:`getup.sim.mujoco.footfalls`); the summary's entries are those of getup's engine
(:func:`getup.sim.simulate.run_loop`).
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from getup.sim import falls
from getup.sim.mujoco import footfalls, measure
from getup.sim.mujoco.engine import FEEDS, MjPlant, plant_for
from getup.sim.mujoco.estimator import Predictor
from getup.sim.mujoco.sensors import Observer, Sensors
from getup.sim.mujoco.settings import MujocoSettings
from getup.sim.perturb import check_kick

DEFAULT_SETTINGS = MujocoSettings()
DEFAULT_SENSORS = Sensors()
ROBOT = "robot"
ROBOT_SENSORS = {"joint_state": "encoders", "foot": "ankle"}
"""What the ``robot`` controller reads whatever the sensors say: the joint encoders (q_1
the ankle's) and the ankle's force sensor (:mod:`getup.sim.robot`)."""


def sensors_for(controller: str, sensors: Sensors) -> Sensors:
    """The sensors a controller reads: ``robot`` its own (:data:`ROBOT_SENSORS`, with the
    given noise, delay and estimator), the others those given."""
    return dataclasses.replace(sensors, **ROBOT_SENSORS) if controller == ROBOT else sensors


def run_loop(setting, controller: str = "qp", perturbation: dict | None = None,
             kick: dict | None = None, record: bool = True, stop_on_fall: bool | None = None,
             settings: MujocoSettings = DEFAULT_SETTINGS, sensors: Sensors = DEFAULT_SENSORS,
             noise_seed=0, **options) -> tuple[dict, dict]:
    """Simulate one controller in MuJoCo; no files (as :func:`getup.sim.simulate.run_loop`).

    ``noise_seed`` seeds the sensors' noise (:class:`~getup.sim.mujoco.sensors.Observer`).

    Returns
    -------
    result : dict
        The summary entries of :func:`getup.sim.simulate.run_loop`, plus ``_plant`` (the
        plant's body, law, settings, the MJCF, sub-steps and settle report).
    arrays : dict
        simulation.npz's arrays with ``mj_qpos``, ``mj_qvel`` and ``foot_pose``.
    """
    from getup.sim.controllers import KINDS
    from getup.sim.plant import Plant
    from getup.sim.simulate import HOLD, make_controller

    if controller not in KINDS:
        raise ValueError(f"controller: {controller!r} is not one of {', '.join(KINDS)}")
    check_kick(kick)
    sensors = sensors_for(controller, sensors)
    t_start = time.perf_counter()
    dt, ref = setting.dt, setting.ref
    M = round((ref.T + HOLD) / dt)
    times = np.arange(M) * dt
    plant, (model_p, cp_p, s) = plant_for(setting, perturbation, settings)
    nominal = Plant(setting.model, setting.contact, dt, setting.method, setting.functions)
    ctrl = make_controller(controller, ref, nominal, times, setting.u_max,
                           cache=setting.cache, **options)
    settle = plant.settle(ref.q[0], s.settle, ctrl.u_ff[0], s.settle_free)
    t_loop = time.perf_counter()
    stop = stop_on_fall if stop_on_fall is not None else controller != "open"
    predictor = None if sensors.estimator == "none" else Predictor(
        Plant(setting.model, setting.contact, dt, setting.method, setting.functions),
        sensors.delay, rate_gain=sensors.rate_gain)
    loop = _loop(plant, ctrl, setting, M, kick, stop, model_p, Observer(sensors, noise_seed),
                 predictor)
    result = _result(setting, ctrl, loop, M, t_start, t_loop)
    result["controller"]["sensors"] = sensors.record()
    result["start_shift"] = float(np.max(np.abs(loop["X"][0, :5] - ref.q[0])))
    result["_plant"] = {"model": model_p, "contact": cp_p, "settings": s, "xml": plant.xml,
                        "substeps": plant.n, "timestep": plant.timestep, "settle": settle}
    arrays = {}
    if record:
        last, X = loop["last"], loop["X"]
        arrays = {"t": np.arange(last + 1) * dt, "q": X[:, :5], "qd": X[:, 5:],
                  "u": loop["U"], "u_ff": ctrl.u_ff[:last], "q_ref": loop["q_ref"],
                  "fc": loop["FC"], "foot": loop["FOOT"], "mj_qpos": loop["QPOS"],
                  "mj_qvel": loop["QVEL"], "foot_pose": loop["QPOS"][:, plant.idx.foot_qpos]}
    return result, arrays


def _loop(plant: MjPlant, ctrl, setting, M: int, kick: dict | None, stop_on_fall: bool,
          model_p, observer: Observer, predictor: Predictor | None) -> dict:
    """The control loop proper; returns the recorded arrays (cut at the end) and events."""
    from getup.sim.simulate import TOUCH_FORCE

    d, idx, dt = plant.data, plant.idx, setting.dt
    times = np.arange(M) * dt
    QPOS, QVEL = np.zeros((M + 1, plant.model.nq)), np.zeros((M + 1, plant.model.nv))
    U, FC, FOOT = np.zeros((M, 5)), np.zeros((M, 5, 2)), np.zeros((M, 3))
    QPOS[0], QVEL[0] = d.qpos, d.qvel
    monitor = footfalls.PoseMonitor(model_p.a0f, model_p.a0b, dt, float(plant.pose()[0]))
    kick_k = None if kick is None else int(np.ceil(kick["t"] / dt - 1e-9))
    outside = [i for i in range(1, 6) if i not in setting.active]
    touch_limit = TOUCH_FORCE * model_p.weight
    touches: dict[int, float] = {}
    ending, measured, last = falls.Ending(monitor, stop_on_fall), None, M
    if hasattr(ctrl, "preflight"):  # the sensors read at rest, before the first torque
        measured = measure.read(d, idx)[3] if observer.s.foot == "ankle" else None
        ctrl.preflight(observer(plant.observed(observer.s.joint_state), measured)[1])
    for k in range(M):
        if k == kick_k:
            d.qvel[idx.joint_qvel] += np.asarray(kick["dqd"], dtype=float)
        x_seen, f_seen = observer(plant.observed(observer.s.joint_state), measured)
        if predictor is not None:
            x_seen = predictor(x_seen)
        u = ctrl(k, x_seen, f_seen)
        if predictor is not None:
            predictor.applied_torque(u)
        meas = plant.period(u)
        sole, points, warn = meas.sole, meas.points, meas.warning
        measured = FEEDS[observer.s.foot](meas)
        U[k], FC[k], FOOT[k] = u, points, (sole[0], sole[1], meas.xp)
        QPOS[k + 1], QVEL[k + 1] = d.qpos, d.qvel
        for i in outside:
            if points[i - 1, 1] > touch_limit and i not in touches:
                touches[i] = float(times[k])
        if ending(float(times[k]), warn or falls.diverged(plant.state(), 0.0),
                  d.qpos[idx.foot_qpos]):
            last = k + 1
            break
    q_all, _ = setting.ref.state(np.append(times, M * dt))
    return {"QPOS": QPOS[:last + 1], "QVEL": QVEL[:last + 1], "U": U[:last],
            "FC": FC[:last], "FOOT": FOOT[:last], "last": last, "fall": ending.fall,
            "touches": touches, "q_ref": q_all[:last + 1],
            "X": np.hstack([QPOS[:last + 1, idx.joint_qpos], QVEL[:last + 1, idx.joint_qvel]])}


def _result(setting, ctrl, loop: dict, M: int, t_start: float, t_loop: float) -> dict:
    """The summary entries of a finished loop (the keys of getup's run_loop)."""
    from getup.sim.simulate import FINAL_RATE, SUCCESS_ERROR, TRACE_DT, failed_rules

    dt, X, last, fall = setting.dt, loop["X"], loop["last"], loop["fall"]
    wall_loop = time.perf_counter() - t_loop
    err = np.max(np.abs(X[:, :5] - loop["q_ref"]), axis=1)
    over = np.nonzero(err > 0.1)[0]
    final_error, final_rate = float(err[-1]), float(np.max(np.abs(X[-1, 5:])))
    max_error = float(np.max(err))
    success = (fall is None and max_error < SUCCESS_ERROR and final_error <= setting.goal_tol
               and final_rate < FINAL_RATE)
    broken = failed_rules(max_error, final_error, final_rate, setting.goal_tol)
    FOOT = loop["FOOT"]
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.abs(FOOT[:, 0]) / np.where(FOOT[:, 1] > 0, FOOT[:, 1], np.nan)
    pose = loop["QPOS"][:, :3]
    result = {
        "controller": ctrl.params(), "duration": float(M * dt), "simulated": float(last * dt),
        "success": bool(success), "failed_rules": broken, "fall": fall,
        "max_error": max_error,
        "final_error": final_error, "final_rate": final_rate,
        "divergence_t": float(over[0] * dt) if over.size else None,
        "saturated": float(ctrl.saturated / max(last, 1)),
        "touches_outside_F": sorted(loop["touches"]),
        "touch_times": {str(i): t for i, t in sorted(loop["touches"].items())},
        "foot_extremes": {
            "fn0_min": float(np.min(FOOT[:, 1])) if last else None,
            "xp_min": _nan_none(np.nanmin, FOOT[:, 2]),
            "xp_max": _nan_none(np.nanmax, FOOT[:, 2]),
            "friction_ratio_max": _nan_none(np.nanmax, ratio),
            "slip_max": float(np.max(np.abs(pose[:, 0] - pose[0, 0]))),
            "pitch_max": float(np.max(np.abs(pose[:, 2]))),
            "lift_max": float(np.max(np.maximum(
                pose[:, 1] - setting.model.a0b * np.sin(pose[:, 2]),
                pose[:, 1] + setting.model.a0f * np.sin(pose[:, 2]))))},
        "error_trace": {"dt": TRACE_DT,
                        "max_error": err[::max(1, round(TRACE_DT / dt))].tolist()},
        "timing": {"setup_s": float(t_loop - t_start), "loop_s": wall_loop,
                   "linearise_s": ctrl.wall["linearise"], "qp_s": ctrl.wall["qp"],
                   "gains_s": ctrl.wall["setup"], "steps": last},
    }
    if hasattr(ctrl, "qp_report"):
        result["qp"] = ctrl.qp_report()
    return result


def _nan_none(f, a: np.ndarray) -> float | None:
    a = a[np.isfinite(a)]
    return float(f(a)) if a.size else None


def plant_record(info: dict, dt: float) -> dict:
    """The summary's ``plant`` of a MuJoCo simulation (SPEC, Simulation, Engines)."""
    import mujoco

    s = info["settings"]
    return {"engine": "mujoco", "version": mujoco.__version__, "dt": dt,
            "timestep": info["timestep"], "substeps": info["substeps"],
            "integrator": s.integrator, "cone": s.cone, "impratio": s.impratio,
            "solref": list(s.contact_solref()), "solimp": list(s.solimp),
            "foot_mass": s.foot_mass, "geometry": s.geometry, "settings": s.record(),
            "contact": dataclasses.asdict(info["contact"]),
            "stiffness_scale": s.stiffness_scale,
            "model": {k: list(v) if isinstance(v, tuple) else v
                      for k, v in dataclasses.asdict(info["model"]).items()},
            "settle": info["settle"], "fall_rules": footfalls.rules()}


def mc_plant_record(settings: MujocoSettings, dt: float, law) -> dict:
    """A MuJoCo Monte Carlo's ``plant``: the settings each sample starts from (its
    ``kappa_scale`` multiplies ``stiffness_scale``, its ``mu`` replaces the law's)."""
    import mujoco

    return {"engine": "mujoco", "version": mujoco.__version__, "dt": dt,
            "timestep": dt / settings.substeps(dt), "substeps": settings.substeps(dt),
            "integrator": settings.integrator, "cone": settings.cone,
            "impratio": settings.impratio, "solref": list(settings.solref),
            "solimp": list(settings.solimp), "foot_mass": settings.foot_mass,
            "geometry": settings.geometry, "settings": settings.record(),
            "contact": dataclasses.asdict(law),
            "kappa_scale_applies_to": "solref time constant / sqrt(kappa_scale)",
            "fall_rules": footfalls.rules()}


def simulate(run_path, controller: str = "qp", dt: float | None = None,
             perturbation: dict | None = None, label: str | None = None,
             kick: dict | None = None, setting=None,
             settings: MujocoSettings = DEFAULT_SETTINGS, sensors: Sensors = DEFAULT_SENSORS,
             force: bool = False, **options) -> dict:
    """Simulate a run's plan in MuJoCo and write ``RUN/sim/<label>/`` (with model.xml).

    Parameters
    ----------
    run_path : str or Path
        The run folder.
    controller : {'open', 'tvlqr', 'qp'}
    dt : float, optional
        Control period, s (default :data:`getup.sim.DT`).
    perturbation, label, kick, options
        As :func:`getup.sim.simulate.simulate` takes them.
    setting : getup.sim.simulate.Setting, optional
        Reuse a loaded run and compiled step.
    settings : MujocoSettings
    sensors : Sensors
    force : bool
        Replace an earlier simulation of this label (never a Monte Carlo, nor a folder
        holding files getup did not write); checked before anything runs.

    Returns
    -------
    dict
        The summary written.
    """
    from getup.io.outputs import SIMULATION, check_output
    from getup.io.runs import as_run
    from getup.io.sims import check_label, write_simulation
    from getup.sim import DT
    from getup.sim.provenance import provenance
    from getup.sim.simulate import load_setting

    check_label(label)
    run_path = as_run(run_path)  # read once: the destination's run, and the setting's
    check_output(run_path.path / "sim" / (label or controller), SIMULATION, force=force)
    t0 = time.perf_counter()
    setting = setting or load_setting(run_path, DT if dt is None else dt)
    result, arrays = run_loop(setting, controller, perturbation, kick, settings=settings,
                              sensors=sensors, **options)
    info = result.pop("_plant")
    summary = {"run": str(setting.run_path), **result}
    summary["plant"] = plant_record(info, setting.dt)
    summary["perturbation"] = None if not perturbation and kick is None else {
        **(perturbation or {}), **({"kick": kick} if kick else {})}
    summary["wall_s"] = time.perf_counter() - t0
    summary["provenance"] = {**provenance(), "mujoco": _version()}
    folder = setting.run_path / "sim" / (label or controller)
    write_simulation(folder, summary, arrays, files={"model.xml": info["xml"]}, force=force)
    return summary


def _version() -> str:
    import mujoco

    return mujoco.__version__
