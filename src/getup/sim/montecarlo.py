"""Monte Carlo robustness of a run's plan under a controller (``RUN/sim/mc-<label>/``).

Each sample perturbs the plant (never the controller's model), drawn in turn from one
``numpy.random.default_rng(seed)`` as the samples are handed to the pool (so that they do
not depend on the pool, and memory does not grow with their number before they run):

- every link's mass and inertia, independently, by a factor uniform in [1 - REL, 1 + REL];
- the friction coefficient mu, uniform in MU_RANGE;
- the contact stiffness kappa, by a factor log-uniform in KAPPA_RANGE;
- a joint-rate kick of norm ``kick`` (rad/s) in a uniformly random direction of R^5, at a
  time uniform over the plan's horizon.

A sample survives (``success``) when the foot does not fall and the worst joint error
stays under 0.3 rad. Its kick is *recoverable in principle with a flat foot* unless, at
the kick, the plan stands on the foot alone (every planned contact force of that interval
below 5 % of M g) and the capture point of the kicked reference state,
x_com + v_com,x / sqrt(g / y_com), lies off the sole [-a0b, a0f]: the body could then only
be saved by a step or another contact, which the plan does not have.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import numbers
import time
from collections.abc import Iterator
from pathlib import Path

import casadi as ca
import numpy as np

from getup import procs
from getup.io.limits import SAMPLES, WORKERS, check_count
from getup.io.names import NLINK
from getup.io.outputs import MONTECARLO, check_output
from getup.io.records import ConfigError
from getup.io.runs import Run, as_run
from getup.io.sims import check_label, write_montecarlo
from getup.model.kinematics import capture_point
from getup.sim import DT, KICK_MAX
from getup.sim.perturb import check_contact, perturbed
from getup.sim.provenance import provenance
from getup.sim.setting import METHOD, check_engine, check_step, load_setting
from getup.sim.simulate import SUCCESS_ERROR, TOUCH_FORCE, check_controller, run_loop

REL = 0.10
MU_RANGE = (0.8, 1.2)
KAPPA_RANGE = (0.5, 4.0)


def iter_samples(seed: int, kick: float, T: float) -> Iterator[dict]:
    """The perturbations (plant and kick) of a seed, one at a time, without end.

    Parameters
    ----------
    seed : int
        Seed of :func:`numpy.random.default_rng`.
    kick : float
        Norm of each joint-rate kick, rad/s.
    T : float
        The plan's horizon, s; the kick times are uniform in [0, T].

    Yields
    ------
    dict
        JSON-friendly: ``m_scale``, ``I_scale`` (5 factors), ``mu``, ``kappa_scale`` and
        ``kick`` {``t`` s, ``dqd`` (5,) rad/s}.
    """
    rng = np.random.default_rng(seed)
    while True:
        m = rng.uniform(1 - REL, 1 + REL, NLINK)
        inertia = rng.uniform(1 - REL, 1 + REL, NLINK)
        mu = rng.uniform(*MU_RANGE)
        kappa = math.exp(rng.uniform(math.log(KAPPA_RANGE[0]), math.log(KAPPA_RANGE[1])))
        d = rng.normal(size=NLINK)
        d *= kick / np.linalg.norm(d)
        yield {"m_scale": m.tolist(), "I_scale": inertia.tolist(), "mu": float(mu),
               "kappa_scale": float(kappa),
               "kick": {"t": float(rng.uniform(0.0, T)), "dqd": d.tolist()}}


def draw_samples(n: int, seed: int, kick: float, T: float) -> list[dict]:
    """The first ``n`` perturbations of :func:`iter_samples` (same arguments), as a list."""
    return list(itertools.islice(iter_samples(seed, kick, T), n))


def wilson(k: int, n: int, z: float = 1.959964) -> list[float]:
    """Wilson score 95 % interval [low, high] of k successes in n trials.

    Parameters
    ----------
    k : int
        Successes.
    n : int
        Trials; 0 gives [0, 1].
    z : float
        Standard normal quantile of the level (1.96: 95 %).
    """
    if n == 0:
        return [0.0, 1.0]
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return [max(0.0, centre - half), min(1.0, centre + half)]


def _capture_function(model) -> ca.Function:
    q, qd = ca.SX.sym("q", NLINK), ca.SX.sym("qd", NLINK)
    return ca.Function("xi", [q, qd], [capture_point(model, q, qd)])


def recoverable(setting, kick: dict) -> tuple[bool, str]:
    """Whether a kick is recoverable in principle with a flat foot (module docstring).

    Parameters
    ----------
    setting : Setting
        The run's reference, nominal body and planned contact forces.
    kick : dict
        {``t`` s, ``dqd`` (5,) rad/s}, as :func:`draw_samples` makes it.

    Returns
    -------
    recoverable : bool
    reason : str
        What decided it, for the results.
    """
    ref, model = setting.ref, setting.model
    t = float(kick["t"])
    k = int(ref.interval(np.array([t]))[0])
    traj_fc = setting.plan_fc
    loaded = []
    if traj_fc is not None:
        loaded = [i + 1 for i in range(NLINK)
                  if traj_fc[k, i, 1] > TOUCH_FORCE * model.weight]
    if loaded:
        return True, f"contacts {loaded} carry load at t = {t:.2f} s"
    q, qd = ref.state(np.array([t]))
    xcp = float(_capture_function(model)(q[0], qd[0] + np.asarray(kick["dqd"])))
    inside = -model.a0b <= xcp <= model.a0f
    return inside, (f"on the foot alone at t = {t:.2f} s, capture point {xcp:+.3f} m "
                    f"{'on' if inside else 'off'} the sole")


_WORKER: dict = {}


def _loop_of(engine: str):
    """The loop of an engine: getup's :func:`run_loop` or MuJoCo's (same keywords but
    ``contact``, which MuJoCo does not take)."""
    if engine == "getup":
        return run_loop
    from getup.sim.mujoco.loop import run_loop as mujoco_loop

    def loop(setting, controller, contact, **kw):
        return mujoco_loop(setting, controller, **kw)
    return loop


def _one(args: tuple[int, dict, str, str, dict, str, int]) -> dict:
    index, pert, controller, contact, options, engine, seed = args
    setting = _WORKER["setting"]
    plant = {k: v for k, v in pert.items() if k != "kick"}
    own = {"noise_seed": (seed, index)} if engine == "mujoco" else {}  # the sensors' noise
    try:
        res, _ = _loop_of(engine)(setting, controller, contact, perturbation=plant,
                                  kick=pert["kick"], record=False, **own, **options)
    except Exception as exc:
        return {"index": index, "perturbation": pert, "success": False,
                "fall": {"t": None, "kind": "diverged",
                         "detail": f"the simulation raised {exc!r}"},
                "max_error": None, "final_error": None}
    success = res["fall"] is None and res["max_error"] < SUCCESS_ERROR
    return {"index": index, "perturbation": pert, "success": bool(success), "fall": res["fall"],
            "max_error": res["max_error"], "final_error": res["final_error"],
            "touches_outside_F": res["touches_outside_F"], "saturated": res["saturated"],
            "error_trace": res["error_trace"],
            "wall_s": res["timing"]["loop_s"] + res["timing"]["setup_s"]}


def check_montecarlo(n: int, seed: int, kick: float, jobs: int) -> None:
    """Refuse a Monte Carlo's counts and kick before any work (``getup simulate`` too).

    Raises
    ------
    ConfigError
        ``field`` ``samples`` (n: an integer >= 1), ``seed`` (an integer >= 0), ``kick``
        (rad/s in [0, :data:`getup.sim.KICK_MAX`]) or ``jobs`` (an integer >= 1).
    """
    for field, value, low in (("samples", n, 1), ("seed", seed, 0), ("jobs", jobs, 1)):
        if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
            raise ConfigError(f"{value!r} must be an integer >= {low}", field=field)
    if isinstance(kick, bool) or not isinstance(kick, numbers.Real) \
            or not 0 <= kick <= KICK_MAX:
        raise ConfigError(f"{kick!r} rad/s is outside the allowed range [0, {KICK_MAX:g}]",
                          field="kick")


def run_montecarlo(run_path: Run | str | Path, controller: str = "qp", n: int = 100, seed: int = 0,
                   kick: float = 0.2, label: str | None = None, dt: float = DT,
                   method: str = METHOD, jobs: int = 2, contact: str = "nominal",
                   force: bool = False, engine: str = "getup", **options) -> dict:
    """Run n perturbed samples and write ``RUN/sim/mc-<label>/results.json``.

    Parameters
    ----------
    run_path : Run, str or Path
        The run folder, or a run read from one (as :func:`simulate` takes it).
    controller : {'open', 'tvlqr', 'qp'}
    n : int
        Samples, 1 to :data:`getup.io.limits.SAMPLES`; drawn as they are handed out.
    seed : int
    kick : float
        Norm of the joint-rate kick, rad/s (>= 0).
    label : str, optional
        Default the controller's name.
    dt, method
        Plant step (s) and integrator.
    jobs : int
        Worker processes, 1 (in this process) to :data:`getup.io.limits.WORKERS`.
    contact : {'nominal', 'sharp'}
        The plant's contact law before each sample's perturbation: the run's, or sharpened
        (:func:`getup.sim.plant.sharp`); recorded in ``plant``.
    force : bool
        Replace an earlier Monte Carlo of this label (never a simulation, nor a folder
        holding files getup did not write); checked before any sample runs.
    engine : {'getup', 'mujoco'}
        The plant (:func:`getup.sim.simulate.simulate`); MuJoCo's takes ``settings=`` and
        ``sensors=`` among ``options`` and applies each sample's ``kappa_scale`` to its
        contact stiffness (docs/mujoco.md).
    options
        weights= / settings= of the controller.

    Returns
    -------
    dict
        The results.json contents. A Ctrl-C ends the run early; the samples done are kept
        and ``interrupted`` is true.

    Raises
    ------
    ConfigError
        An argument not allowed, naming it (:func:`check_montecarlo`, and ``label``,
        ``controller``, ``contact``, ``dt`` as :func:`simulate` refuses them), before any work.
    RunFormatError
        A run folder the reader refuses.
    """
    options = _checked(controller, n, seed, kick, label, dt, method, jobs, contact, engine,
                       options)
    run_path = as_run(run_path)  # read once: the destination's run, and the setting's
    folder = run_path.path / "sim" / f"mc-{label or controller}"
    check_output(folder, MONTECARLO, force=force)
    t0 = time.perf_counter()
    setting = load_setting(run_path, dt, method)
    _, law = perturbed(setting.model, setting.contact, contact)  # an unknown law: refused
    if controller != "open":  # the gains are the nominal model's: computed once, shared
        _loop_of(engine)(setting, controller, contact, record=False, **options)
    perts = itertools.islice(iter_samples(seed, kick, setting.ref.T), n)
    tasks = ((i, p, controller, contact, options, engine, seed) for i, p in enumerate(perts))
    rows, interrupted = _run_samples(setting, tasks, jobs)
    results = {
        "run": str(setting.run_path),
        "controller": {"kind": controller, **{k: v.record() if hasattr(v, "record") else repr(v)
                                              for k, v in options.items()}},
        "n": n, "done": len(rows), "seed": seed, "kick": kick, **_rates(rows),
        "perturbation_ranges": {"mass_inertia_rel": REL, "mu": list(MU_RANGE),
                                "kappa_scale": list(KAPPA_RANGE), "kappa_draw": "log-uniform"},
        "plant": _plant(engine, method, dt, law, contact, options),
        "falls": _fall_counts(rows),
        "samples": rows, "interrupted": interrupted,
        "wall_s": time.perf_counter() - t0, "jobs": jobs, "provenance": provenance(),
    }
    write_montecarlo(setting.run_path / "sim" / f"mc-{label or controller}", results,
                     force=force)
    return results


def _checked(controller: str, n: int, seed: int, kick: float, label: str | None, dt: float,
             method: str, jobs: int, contact: str, engine: str, options: dict) -> dict:
    """Refuse a Monte Carlo's arguments before any work (ConfigError naming the field, as
    :func:`run_montecarlo` says); the controller's options as the samples take them (the
    sensors a controller reads, in MuJoCo)."""
    check_count(n, "samples", SAMPLES)
    check_count(jobs, "jobs", WORKERS)
    check_montecarlo(n, seed, kick, jobs)
    check_label(label)
    check_engine(engine, contact)
    engine_options = ("settings", "sensors") if engine == "mujoco" else ()  # MuJoCo's own
    check_controller(controller, {k: v for k, v in options.items() if k not in engine_options})
    if engine == "getup":
        check_contact(contact)
    check_step(dt, method)
    if engine == "mujoco" and "sensors" in options:
        from getup.sim.mujoco.loop import sensors_for

        options = {**options, "sensors": sensors_for(controller, options["sensors"])}
    return options


def _run_samples(setting, tasks: Iterator[tuple], jobs: int) -> tuple[list[dict], bool]:
    """Every sample's row (:func:`_one`), in this process (``jobs`` 1) or on a pool of
    forked workers (:func:`getup.procs.fork_map`), sorted by index and each judged
    :func:`recoverable`; and whether a Ctrl-C ended the run early (the rows done kept)."""
    rows, interrupted = [], False
    try:
        _WORKER["setting"] = setting  # forked workers inherit the compiled step
        if jobs <= 1:
            for t in tasks:
                rows.append(_one(t))
        else:
            procs.fork_map(_one, tasks, jobs, rows)
    except KeyboardInterrupt:
        interrupted = True
    rows.sort(key=lambda r: r["index"])
    for r in rows:
        r["recoverable"], r["recoverable_why"] = recoverable(setting, r["perturbation"]["kick"])
    return rows, interrupted


def _rates(rows: list[dict]) -> dict:
    """The results' success rates, of all samples done and of the recoverable ones, with
    their Wilson intervals, and the count of recoverable samples."""
    done = len(rows)
    ok = sum(r["success"] for r in rows)
    rec_rows = [r for r in rows if r["recoverable"]]
    ok_rec = sum(r["success"] for r in rec_rows)
    return {"success_rate": ok / done if done else None, "ci95": wilson(ok, done),
            "success_rate_recoverable": ok_rec / len(rec_rows) if rec_rows else None,
            "ci95_recoverable": wilson(ok_rec, len(rec_rows)), "recoverable": len(rec_rows)}


def _plant(engine: str, method: str, dt: float, law, contact: str, options: dict) -> dict:
    """The results' ``plant``: getup's integrator and law, or MuJoCo's settings."""
    if engine == "getup":
        return {"engine": "getup", "integrator": method, "dt": dt,
                "contact": dataclasses.asdict(law), "contact_kind": contact}
    from getup.sim.mujoco.loop import DEFAULT_SETTINGS, mc_plant_record

    return mc_plant_record(options.get("settings", DEFAULT_SETTINGS), dt, law)


def _fall_counts(rows: list[dict]) -> dict:
    counts: dict[str, int] = {}
    for r in rows:
        if r["fall"] is not None:
            counts[r["fall"]["kind"]] = counts.get(r["fall"]["kind"], 0) + 1
        elif not r["success"]:
            counts["error>0.3"] = counts.get("error>0.3", 0) + 1
    return counts
