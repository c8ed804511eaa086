"""Play a run's plan on the simulated plant: :func:`simulate` (docs/conventions.md, Simulation).

``simulate(run_path, controller="qp")`` reads the run folder, builds the plant (the run's
body and contact law, optionally sharpened or perturbed), plays the plan plus a hold of
HOLD seconds at the final pose, and writes ``RUN/sim/<label>/`` with ``simulation.npz``
and ``summary.json`` (format getup.sim/1). :func:`run_loop` is the loop itself, without
files, for the Monte Carlo; what both take, a :class:`~getup.sim.setting.Setting`, is
:mod:`getup.sim.setting`'s.
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np

from getup.io.outputs import SIMULATION, check_output
from getup.io.records import ConfigError, expect
from getup.io.runs import Run, as_run
from getup.io.sims import check_label, write_simulation
from getup.sim import DT, falls
from getup.sim.controllers import KINDS, Controller, Tvlqr
from getup.sim.foot_qp import FootQp
from getup.sim.perturb import check_contact, check_kick, check_perturbation, perturbed
from getup.sim.plant import Plant, param_vector, rest_function
from getup.sim.provenance import provenance
from getup.sim.reference import Reference
from getup.sim.robot import RobotController
from getup.sim.setting import METHOD, Setting, load_setting

HOLD = 2.0
"""Seconds the reference holds the final pose after the plan's horizon."""
OPTIONS = {"open": (), "tvlqr": ("weights",), "qp": ("weights", "settings", "compliance"),
           "robot": ("robot_settings",)}
"""The keyword options each controller takes (:func:`make_controller`, besides ``cache``)."""
SUCCESS_ERROR = 0.3
"""Largest joint error, rad, over the whole simulation for a success."""
FINAL_RATE = 0.1
"""Largest joint rate at the end, rad/s, for a success."""
TRACE_DT = 0.05
"""Sampling of the joint-error trace kept in a summary (for Monte Carlo envelopes), s."""
TOUCH_FORCE = 0.05
"""A contact point outside F touches when its normal force exceeds this fraction of M g."""


def check_controller(kind: str, options: dict | None = None) -> None:
    """Refuse an unknown controller or an option it does not take (ConfigError)."""
    if not isinstance(kind, str) or kind not in KINDS:
        raise ConfigError(f"{kind!r} is not one of {', '.join(KINDS)}", field="controller")
    extra = sorted(set(options or {}) - set(OPTIONS[kind]))
    if extra:
        raise ConfigError(f"{kind} takes no option {extra[0]!r} (it takes: "
                          f"{', '.join(OPTIONS[kind]) or 'none'})", field="options")


def make_controller(kind: str, ref: Reference, model_plant: Plant, times: np.ndarray,
                    u_max: np.ndarray, **options) -> Controller:
    """A controller by name (see :data:`KINDS`); ``options`` are weights= / settings=.

    Parameters
    ----------
    kind : {'open', 'tvlqr', 'qp', 'robot'}
    ref : Reference
        The plan on the controller's time axis.
    model_plant : Plant
        The controller's nominal model.
    times : ndarray, shape (M,)
        Start time of each step, s.
    u_max : ndarray, shape (5,)
        Torque limits, N m.
    **options
        Keyword arguments of the controller's class (``cache`` is dropped for ``open``).

    Returns
    -------
    Controller
    """
    cache = options.pop("cache", None)
    check_controller(kind, options)
    if kind == "open":
        return Controller(ref, model_plant, times, u_max)
    if kind == "tvlqr":
        return Tvlqr(ref, model_plant, times, u_max, cache=cache, **options)
    if kind == "robot":
        return RobotController(ref, model_plant, times, u_max, cache=cache, **options)
    return FootQp(ref, model_plant, times, u_max, cache=cache, **options)


def failed_rules(max_error: float, final_error: float, final_rate: float,
                 goal_tol: float) -> list[str]:
    """The success rules (besides "no fall") a simulation broke, each as measured > allowed.

    Parameters
    ----------
    max_error, final_error : float
        Largest and last max_j |q - q_ref|, rad.
    final_rate : float
        Largest |qd| at the end, rad/s.
    goal_tol : float
        The task's goal box, rad.

    Returns
    -------
    list of str
        E.g. ``["max error 1.0084 rad >= 0.3 rad"]``; empty when every rule holds.
    """
    out = []
    if not max_error < SUCCESS_ERROR:
        out.append(f"max error {max_error:.4f} rad >= {SUCCESS_ERROR:g} rad")
    if not final_error <= goal_tol:
        out.append(f"final error {final_error:.4f} rad > the goal box {goal_tol:g} rad")
    if not final_rate < FINAL_RATE:
        out.append(f"final rate {final_rate:.4f} rad/s >= {FINAL_RATE:g} rad/s")
    return out


def run_loop(setting: Setting, controller: str = "qp", contact: str = "nominal",
             perturbation: dict | None = None, kick: dict | None = None,
             record: bool = True, stop_on_fall: bool | None = None,
             rest_start: bool = True, **options) -> tuple[dict, dict]:
    """Simulate one controller on the plant; no files.

    The steps: the plant and controller (:func:`_plant_and_controller`), the start state
    (:func:`_start_state`), the stepping (:func:`_step_loop`), the summary entries
    (:func:`_entries`).

    Parameters
    ----------
    setting : Setting
    controller : {'open', 'tvlqr', 'qp'}
    contact : {'nominal', 'sharp'}
    perturbation : dict, optional
        See :func:`getup.sim.perturb.perturbed`.
    kick : dict, optional
        {'t': s, 'dqd': (5,) rad/s}: added to the joint rates at the first step at or
        after t.
    record : bool
        Keep the arrays (else only the scalars of the summary are computed).
    stop_on_fall : bool, optional
        End the simulation at a foot fall (default for the closed loops); ``open`` goes on
        by default with the welded foot until the state diverges, so that its divergence
        time (the paper's Sec. III-D) is measured even after the foot would have fallen.
    rest_start : bool
        A perturbed or sharpened plant starts from its own rest pose nearest the plan's
        start under the plan's first torque (:func:`getup.sim.plant.rest_function`), the
        shift reported as ``start_shift`` (rad).
    options
        weights= (LqrWeights) / settings= (QpSettings) for the controller.

    Returns
    -------
    result : dict
        The simulation's summary entries (the format's keys from ``controller`` to
        ``saturated``, without ``wall_s`` and ``provenance``), plus ``qp`` statistics for
        that controller.
    arrays : dict
        simulation.npz arrays (docs/conventions.md), cut at the step where a fall or a
        divergence ended it.
    """
    check_controller(controller, options)
    t_start = time.perf_counter()
    M = round((setting.ref.T + HOLD) / setting.dt)
    times = np.arange(M) * setting.dt
    nominal, ctrl, (model_p, cp_p), p_plant = _plant_and_controller(
        setting, controller, contact, perturbation, times, options)
    t_loop = time.perf_counter()
    x, start_shift = _start_state(setting, ctrl.u_ff[0], p_plant,
                                  rest_start and (contact != "nominal" or bool(perturbation)))
    if stop_on_fall is None:
        stop_on_fall = controller != "open"
    check_kick(kick)
    loop = _step_loop(setting, nominal, ctrl, x, p_plant, (model_p, cp_p), times, kick,
                      stop_on_fall)
    result = _entries(setting, ctrl, loop, M, (t_start, t_loop, time.perf_counter()),
                      {"substeps": nominal.substeps, "start_shift": start_shift})
    result["_plant"] = (model_p, cp_p)
    arrays = {}
    if record:
        last, X = loop["last"], loop["X"]
        arrays = {"t": np.arange(last + 1) * setting.dt, "q": X[:, :5], "qd": X[:, 5:],
                  "u": loop["U"], "u_ff": ctrl.u_ff[:last], "q_ref": loop["q_ref"],
                  "fc": loop["FC"], "foot": loop["FOOT"]}
    return result, arrays


def _plant_and_controller(setting: Setting, controller: str, contact: str,
                          perturbation: dict | None, times: np.ndarray, options: dict):
    """The controller's nominal plant, the controller, the plant's body and law, and the
    plant's parameter vector.

    Returns
    -------
    nominal : Plant
        The plan's body and law (what the controller knows).
    ctrl : Controller
    plant : tuple of (ModelParams, ContactParams)
        The simulated body and law (perturbed or sharpened).
    p_plant : ndarray
        Their :func:`getup.sim.plant.param_vector`.
    """
    nominal = Plant(setting.model, setting.contact, setting.dt, setting.method,
                    setting.functions)
    model_p, cp_p = perturbed(setting.model, setting.contact, contact, perturbation)
    p_plant = param_vector(model_p, cp_p)
    ctrl = make_controller(controller, setting.ref, nominal, times, setting.u_max,
                           cache=setting.cache, **options)
    return nominal, ctrl, (model_p, cp_p), p_plant


def _start_state(setting: Setting, u0: np.ndarray, p_plant: np.ndarray,
                 at_rest: bool) -> tuple[np.ndarray, float]:
    """The plant's first state: the plan's, or (``at_rest``) its own rest pose nearest the
    plan's start under the first torque ``u0`` when that lies within 0.1 rad of it.

    Returns
    -------
    x : ndarray (10,)
    start_shift : float
        max |q_rest - q_plan(0)|, rad (0 when the plan's start is kept).
    """
    ref = setting.ref
    x = np.r_[ref.q[0], ref.qd[0]]
    if not at_rest:
        return x, 0.0
    if "rest" not in setting.cache:
        setting.cache["rest"] = rest_function(setting.model)
    q_rest = np.asarray(setting.cache["rest"](ref.q[0], u0, p_plant)).ravel()
    if np.all(np.isfinite(q_rest)) and np.max(np.abs(q_rest - ref.q[0])) < 0.1:
        return np.r_[q_rest, ref.qd[0]], float(np.max(np.abs(q_rest - ref.q[0])))
    return x, 0.0


def _step_loop(setting: Setting, nominal: Plant, ctrl: Controller, x: np.ndarray,
               p_plant: np.ndarray, plant: tuple, times: np.ndarray, kick: dict | None,
               stop_on_fall: bool) -> dict:
    """Step the plant under the controller until the end, a divergence or (when asked) a
    fall; the recorded arrays (cut at the last step), the fall and the touches.

    Returns
    -------
    dict
        ``X`` (last + 1, 10), ``U``, ``FC``, ``FOOT`` (last, ...), ``q_ref``, ``last``,
        ``fall``, ``touches`` {point: first time, s}, ``newton_s``.
    """
    model_p, cp_p = plant
    dt, M = setting.dt, len(times)
    X = np.zeros((M + 1, 10))
    U, FC, FOOT = np.zeros((M, 5)), np.zeros((M, 5, 2)), np.zeros((M, 3))
    X[0] = x
    z = nominal.guess()
    ending = falls.Ending(falls.FootMonitor(cp_p.mu, model_p.a0f, model_p.a0b, dt),
                          stop_on_fall)
    measured = None
    kick_k = None if kick is None else int(np.ceil(kick["t"] / dt - 1e-9))
    touch_limit = TOUCH_FORCE * model_p.weight
    outside = [i for i in range(1, 6) if i not in setting.active]
    touches: dict[int, float] = {}
    t_newton, last = 0.0, M
    for k in range(M):
        if kick_k is not None and k == kick_k:
            x = x.copy()
            x[5:] += np.asarray(kick["dqd"], dtype=float)
        u = ctrl(k, x, measured)
        t0 = time.perf_counter()
        st = nominal.step(x, u, z, p_plant)
        t_newton += time.perf_counter() - t0
        x, z = st.x1, st.z
        ft0, fn0 = st.reaction
        xp = float(falls.centre_of_pressure(u[0], ft0, fn0, model_p.h0))
        U[k], FC[k], FOOT[k] = u, st.fc, (ft0, fn0, xp)
        X[k + 1] = x
        measured = st.reaction
        for i in outside:
            if st.fc[i - 1, 1] > touch_limit and i not in touches:
                touches[i] = times[k]
        if ending(float(times[k]), falls.diverged(x, st.residual), float(ft0), float(fn0), xp):
            last = k + 1
            break
    q_all, _qd_all = setting.ref.state(np.append(times, M * dt))
    return {"X": X[:last + 1], "U": U[:last], "FC": FC[:last], "FOOT": FOOT[:last],
            "q_ref": q_all[:last + 1], "last": last, "fall": ending.fall,
            "touches": touches, "newton_s": t_newton}


def _entries(setting: Setting, ctrl: Controller, loop: dict, M: int, clock: tuple,
             plant_entries: dict) -> dict:
    """The summary entries of a finished loop (:func:`run_loop`'s ``result`` without
    ``_plant``).

    Parameters
    ----------
    setting, ctrl
    loop : dict
        :func:`_step_loop`'s.
    M : int
        Steps of the whole simulation (plan and hold).
    clock : tuple of float
        perf_counter at the start, at the loop's start and at its end.
    plant_entries : dict
        ``substeps`` (the plant's Newton sub-steps) and ``start_shift``
        (:func:`_start_state`), in the summary between the foot's extremes and the trace.
    """
    dt, X, FOOT, last, fall = setting.dt, loop["X"], loop["FOOT"], loop["last"], loop["fall"]
    t_start, t_loop, t_end = clock
    err = np.max(np.abs(X[:, :5] - loop["q_ref"]), axis=1)
    over = np.nonzero(err > 0.1)[0]
    final_error = float(err[-1])  # at the last simulated step (a fall ends a closed loop)
    final_rate = float(np.max(np.abs(X[-1, 5:])))
    max_error = float(np.max(err))
    failed = failed_rules(max_error, final_error, final_rate, setting.goal_tol)
    ratio = np.abs(FOOT[:, 0]) / np.where(FOOT[:, 1] > 0, FOOT[:, 1], np.nan)
    touches = loop["touches"]
    result = {
        "controller": ctrl.params(),
        "duration": float(M * dt),
        "simulated": float(last * dt),
        "success": bool(fall is None and not failed),
        "failed_rules": failed,
        "fall": fall,
        "max_error": max_error,
        "final_error": final_error,
        "final_rate": final_rate,
        "divergence_t": float(over[0] * dt) if over.size else None,
        "saturated": float(ctrl.saturated / max(last, 1)),
        "touches_outside_F": sorted(touches),
        "touch_times": {str(i): float(t) for i, t in sorted(touches.items())},
        "foot_extremes": {
            "fn0_min": float(np.min(FOOT[:, 1])) if last else None,
            "xp_min": float(np.nanmin(FOOT[:, 2])) if last else None,
            "xp_max": float(np.nanmax(FOOT[:, 2])) if last else None,
            "friction_ratio_max": float(np.nanmax(ratio)) if last else None},
        **plant_entries,
        "error_trace": {"dt": TRACE_DT,
                        "max_error": err[::max(1, round(TRACE_DT / dt))].tolist()},
        "timing": {"setup_s": float(t_loop - t_start), "loop_s": t_end - t_loop,
                   "newton_s": loop["newton_s"], "linearise_s": ctrl.wall["linearise"],
                   "qp_s": ctrl.wall["qp"], "gains_s": ctrl.wall["setup"], "steps": last},
    }
    if hasattr(ctrl, "qp_report"):
        result["qp"] = ctrl.qp_report()
    return result


def simulate(run_path: Run | str | Path, controller: str = "qp", dt: float = DT,
             contact: str = "nominal", perturbation: dict | None = None,
             label: str | None = None, method: str = METHOD, kick: dict | None = None,
             setting: Setting | None = None, force: bool = False, **options) -> dict:
    """Simulate a run's plan and write ``RUN/sim/<label>/``; returns the summary dict.

    The plant is getup's (``plant.engine`` "getup"); MuJoCo's is
    :func:`getup.sim.mujoco.loop.simulate`.

    Parameters
    ----------
    run_path : Run, str or Path
        The run folder, or a run read from one (as :func:`getup.check.check_run` takes it).
    controller : {'open', 'tvlqr', 'qp'}
    dt : float
        Step of plant and controller, s, in :data:`getup.sim.DT_RANGE`.
    contact : {'nominal', 'sharp'}
    perturbation : dict, optional
        See :func:`getup.sim.perturb.perturbed`.
    label : str, optional
        Folder name under ``RUN/sim``; default the controller's name.
    method : {'radau2', 'euler'}
    kick : dict, optional
        See :func:`run_loop`.
    setting : Setting, optional
        Reuse a loaded run and compiled step.
    force : bool
        Replace an earlier simulation of this label (never a Monte Carlo, nor a folder
        holding files getup did not write); checked before anything is compiled.

    Returns
    -------
    dict
        The summary written (docs/conventions.md), with ``failed_rules``: the success rules
        broken, as measured against allowed (:func:`failed_rules`).

    Raises
    ------
    ConfigError
        An argument not allowed (naming it: ``controller``, ``dt``, ``contact``, ``label``,
        ``perturbation``, ``kick``, ``options``), before any work.
    RunFormatError
        A run folder the reader refuses.
    """
    check_label(label)
    expect(setting, Setting, "setting", "a Setting (load_setting) or None", optional=True)
    check_controller(controller, options)
    check_contact(contact)
    check_perturbation(perturbation or {})
    check_kick(kick)
    run_path = as_run(run_path)  # read once: the destination's run, and the setting's
    check_output(run_path.path / "sim" / (label or controller), SIMULATION, force=force)
    t0 = time.perf_counter()
    setting = setting or load_setting(run_path, dt, method)
    result, arrays = run_loop(setting, controller, contact, perturbation, kick, **options)
    model_p, cp_p = result.pop("_plant")
    summary = {"run": str(setting.run_path), **result}
    summary["plant"] = {"engine": "getup", "integrator": setting.method, "dt": setting.dt,
                        "contact": dataclasses.asdict(cp_p), "contact_kind": contact,
                        "model": {k: list(v) if isinstance(v, tuple) else v
                                  for k, v in dataclasses.asdict(model_p).items()},
                        "all_contacts_live": True, "fall_rules": falls.rules()}
    summary["perturbation"] = None if not perturbation and kick is None else {
        **(perturbation or {}), **({"kick": kick} if kick else {})}
    summary["wall_s"] = time.perf_counter() - t0
    summary["provenance"] = provenance()
    folder = setting.run_path / "sim" / (label or controller)
    write_simulation(folder, summary, arrays, force=force)
    return summary
