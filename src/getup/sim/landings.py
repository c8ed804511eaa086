"""Landings: a simulation's contact force after each touchdown against the plan's.

A touchdown is the first control period in which a point of F carries more than
``threshold`` after carrying at most that for ``quiet`` seconds (or since the start). Over
``window`` seconds from it, the simulated normal force is compared with the plan's at the
same times (the plan's forces are interval means, placed at the interval midpoints and
interpolated linearly): ``mean_ratio`` is the ratio of the means (of the impulses) and
``peak_ratio`` that of the peaks. A rigid floor stops a landing limb in one step: the
robust plans' touchdowns at 0.1-0.3 m/s hit 5-20 times the planned force at the peak
(docs/simulation.md, Hard floor).
"""

from __future__ import annotations

import numpy as np

WINDOW = 0.02
"""s after a touchdown over which the forces are compared."""
THRESHOLD = 20.0
"""N: a point carrying more has touched down."""
QUIET = 0.1
"""s a point must have carried at most THRESHOLD before a touchdown."""


def touchdowns(fn: np.ndarray, dt: float, threshold: float = THRESHOLD,
               quiet: float = QUIET) -> list[int]:
    """Indices of the touchdowns of one point's normal force sampled every dt.

    Parameters
    ----------
    fn : ndarray (M,)
        Normal force, N.
    dt : float
        Sampling period, s.
    threshold, quiet : float
        N and s (module docstring).

    Returns
    -------
    list of int
    """
    n = max(1, round(quiet / dt))
    over = np.asarray(fn) > threshold
    return [k for k in range(len(over))
            if k > 0 and over[k] and not over[max(0, k - n):k].any()]


def landing_ratios(plan_t: np.ndarray, plan_fn: np.ndarray, t: np.ndarray, fn: np.ndarray,
                   active: tuple[int, ...], window: float = WINDOW,
                   threshold: float = THRESHOLD) -> list[dict]:
    """The touchdowns of a simulation's points of F and their force against the plan's.

    Parameters
    ----------
    plan_t : ndarray (N + 1,)
        The plan's node times, s (its forces are interval means at the midpoints).
    plan_fn : ndarray (N, 5)
        The plan's normal forces at O1..O5, N.
    t : ndarray (M,)
        The simulation's control times, s (uniform).
    fn : ndarray (M, 5)
        The simulation's normal forces at O1..O5 over each period, N.
    active : tuple of int
        The set F (1-based).
    window, threshold : float
        s and N (module docstring).

    Returns
    -------
    list of dict
        One per touchdown, in time order: ``point`` (1-based), ``t`` (s), ``peak`` and
        ``peak_plan`` (N), ``mean`` and ``mean_plan`` (N), ``mean_ratio``, ``peak_ratio``
        (the plan's values floored at 1 N).
    """
    plan_t, t = np.asarray(plan_t, dtype=float), np.asarray(t, dtype=float)
    mid = 0.5 * (plan_t[1:] + plan_t[:-1])
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    n = max(1, round(window / dt)) if dt > 0 else 1
    out = []
    for i in active:
        for k in touchdowns(fn[:, i - 1], dt or 1.0, threshold):
            w = slice(k, k + n)
            sim = np.asarray(fn[w, i - 1], dtype=float)
            plan = np.interp(t[w], mid, plan_fn[:, i - 1])
            out.append({"point": i, "t": float(t[k]), "peak": float(sim.max()),
                        "peak_plan": float(plan.max()), "mean": float(sim.mean()),
                        "mean_plan": float(plan.mean()),
                        "mean_ratio": float(sim.mean() / max(plan.mean(), 1.0)),
                        "peak_ratio": float(sim.max() / max(plan.max(), 1.0))})
    return sorted(out, key=lambda d: d["t"])


def simulation_landings(run_path, label: str, window: float = WINDOW) -> list[dict]:
    """:func:`landing_ratios` of the simulation ``RUN/sim/<label>`` against its run's plan.

    Parameters
    ----------
    run_path : str or Path
        The run folder.
    label : str
        The simulation's folder name under ``RUN/sim``.
    window : float
        s.

    Returns
    -------
    list of dict
    """
    from pathlib import Path

    from getup.io.runs import read_run
    from getup.io.sims import read_simulation

    run = read_run(run_path)
    _, arrays = read_simulation(Path(run_path) / "sim" / label)
    t = arrays["t"][:-1]
    return landing_ratios(run.traj["t"], run.traj["fc"][:, :, 1], t, arrays["fc"][:, :, 1],
                          tuple(run.summary["active_contacts"]), window)


def landings_line(landings: list[dict], window: float = WINDOW) -> str:
    """One line for the terminal: each touchdown's mean (and peak) force ratio."""
    if not landings:
        return "landings: none (no point of F touches down)"
    parts = [f"point {d['point']} at {d['t']:.3f} s {d['mean_ratio']:.1f}x "
             f"(peak {d['peak_ratio']:.1f}x)" for d in landings]
    return (f"landings, force over {1e3 * window:.0f} ms / the plan's: " + ", ".join(parts))
