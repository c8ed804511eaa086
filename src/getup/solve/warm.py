"""Re-planning from a neighbour: the final stage started, primal and dual, from a run folder.

A run folder holds, besides the files of docs/conventions.md, ``multipliers.npz``: the
final stage's IPOPT multipliers, as the solver saw them (scaled rows and variables), with
what is needed to carry them to another problem:

| array | shape | meaning |
|---|---|---|
| lam_<block> | (rows, cols) | bound multipliers of layout block q, qd, u, fc (see ocp.layout) |
| lam_g | (N, nc) | multipliers of the stage rows, interval by interval |
| lam_g_extra | (m,) | multipliers of rows beyond the stages' (none on a uniform grid) |
| T, h, weight, f0 | () | horizon (s), interval (s), body weight M g (N), law's f0 (N) |
| rows | (nc,) str | the block of each stage row: defect, foot, law or clear |

:func:`load_neighbour` reads a run and refuses what cannot be carried over (another start
pose, beyond :data:`START_LOOSE`, or another contact set: exit 2 in the CLI,
:class:`ConfigError` with ``field="warm_start"``) and lists what is carried over only
approximately (``looser``, recorded in summary.json);
:func:`start_from` moves its trajectory and multipliers onto the new problem in normalised
time t / T (so another N or T is interpolated), with the multipliers scaled by the ratio of
the interval lengths (the objective is a time integral) and of the units of the rows.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from getup.io.grid import resample
from getup.io.records import ConfigError, expect
from getup.io.run_fields import MULTIPLIERS_FORMAT as FORMAT
from getup.io.run_fields import finite_multipliers
from getup.io.runs import Run, RunFormatError, as_run
from getup.io.task import Task
from getup.model.params import ModelParams
from getup.ocp.problem import Problem
from getup.solve.plan import FORCES

MU_INIT = 1e-4
"""IPOPT's initial barrier parameter for a re-plan (unless the stage sets its own): the
neighbour's optimum is not this problem's, and 1e-4 re-planned T1-T4 in 3-7 % of the cold
iterations where the warm-start default 1e-6 took up to 33 % (docs/notes.md)."""
START_TOL = 1e-6
"""rad: start poses closer than this are the same."""
START_LOOSE = 0.05
"""rad: start poses closer than this (the same pose balanced for another body, say) are
carried over with the difference faded out along the motion, a looser start; farther ones
are refused."""


def multipliers_of(problem: Problem, lam_x: np.ndarray, lam_g: np.ndarray) -> dict:
    """The arrays of ``multipliers.npz`` for a solved problem (see module docstring).

    Parameters
    ----------
    problem : Problem
        The solved final stage.
    lam_x : ndarray, shape (n_variables,)
        IPOPT's bound multipliers, scaled as the solver saw them.
    lam_g : ndarray, shape (n_constraints,)
        IPOPT's constraint multipliers, scaled likewise.

    Returns
    -------
    dict of str to ndarray
    """
    out = {f"lam_{k}": v for k, v in problem.layout.split(lam_x, physical=False).items()}
    n = problem.N * problem.nc
    rows = [name for name, r in problem.g_blocks.items() for _ in range(r)]
    out.update({"format": np.array(FORMAT), "lam_g": lam_g[:n].reshape(problem.N, problem.nc),
                "lam_g_extra": lam_g[n:], "T": np.array(problem.task.T),
                "h": np.array(problem.h), "weight": np.array(problem.model.weight),
                "f0": np.array(problem.form.contact.f0), "rows": np.array(rows)})
    return out


@dataclass
class Neighbour:
    """A run to start the final stage from.

    Attributes
    ----------
    path : Path
    summary : dict
    traj : dict of str to ndarray
        The run's trajectory (the layout of docs/conventions.md).
    multipliers : dict of str to ndarray or None
        ``multipliers.npz``, None if the run has none (then a primal start).
    looser : list of str
        What differs from the task and is carried over only approximately.
    checked : tuple
        What :func:`load_neighbour` checked the run against: (task name, T, N, q_start,
        q_goal, forces, set F, body); :func:`getup.solve.runner.solve_task` refuses a
        neighbour loaded for another problem (:meth:`mismatch`).
    """

    path: Path
    summary: dict
    traj: dict[str, np.ndarray]
    multipliers: dict[str, np.ndarray] | None
    looser: list[str] = field(default_factory=list)
    checked: tuple = ()

    def mismatch(self, task: Task, model: ModelParams, forces: str,
                 active_contacts: tuple[int, ...]) -> str | None:
        """What differs between the problem this neighbour was loaded for and this one.

        Parameters
        ----------
        task, model, forces, active_contacts
            The problem about to be solved (as :func:`load_neighbour` takes them).

        Returns
        -------
        str or None
            The first difference, said for a message; None when it is the same problem.
        """
        if not self.checked:
            return None
        now = _problem_key(task, model, forces, active_contacts)
        names = ("task", "T", "N", "q_start", "q_goal", "forces", "contact set F", "body")
        for name, was, is_ in zip(names, self.checked, now):
            if was != is_ and name in ("q_start", "q_goal", "body"):
                return f"it was loaded for another {name} than this solve's"
            if was != is_:
                return f"it was loaded for {name} {was}, this solve has {is_}"
        return None

    def record(self) -> dict:
        """The ``strategy.warm_start`` entry of summary.json."""
        return {"run": str(self.path), "task": self.summary.get("task"),
                "dual": self.multipliers is not None, "looser": list(self.looser)}


def load_neighbour(path: Run | str | Path, task: Task, model: ModelParams, forces: str,
                   active_contacts: tuple[int, ...]) -> Neighbour:
    """Read run ``path`` as a warm start for ``task``; refuse what cannot be carried over.

    Parameters
    ----------
    path : Run, str or Path
        The run folder to start from, or a run read from one (as
        :func:`getup.check.check_run` takes it).
    task : Task
        The task to solve.
    model : ModelParams
        The body to solve with.
    forces : {'A', 'E'}
        The force scheme of the re-plan; one other than the run's drops the multipliers.
    active_contacts : tuple of int
        The set F of the re-plan; it must be the run's.

    Raises
    ------
    ConfigError
        ``field="warm_start"``: not a run folder (anything the run reader refuses), another
        start pose, another contact set F; ``task``, ``model`` or ``active_contacts`` of
        another kind.
    """
    expect(task, Task, "task", "a Task (getup.load_task)")
    expect(model, ModelParams, "model", "a ModelParams (getup.load_model)")
    if isinstance(active_contacts, str | bytes) or not isinstance(active_contacts, Sequence) \
            or any(isinstance(i, bool) or not isinstance(i, int) for i in active_contacts):
        raise ConfigError(f"expected a list of contact numbers 1..5, got {active_contacts!r}",
                          field="active_contacts")
    try:
        run = as_run(path)
    except RunFormatError as exc:
        raise ConfigError(str(exc), field="warm_start") from None
    s = run.summary
    start = np.asarray(s["q_start"], dtype=float)
    shift = np.max(np.abs(start - np.asarray(task.q_start))) if start.shape == (5,) else np.inf
    if shift > START_LOOSE:
        raise ConfigError(f"{run.path}: its start pose {np.round(start, 4).tolist()} is not "
                          f"the task's {np.round(task.q_start, 4).tolist()}; a warm start "
                          f"needs the same start pose (within {START_LOOSE} rad)",
                          field="warm_start")
    if forces not in FORCES:
        raise ConfigError(f"{forces!r} is not one of {', '.join(FORCES)}", field="forces")
    if tuple(sorted(s["active_contacts"])) != tuple(sorted(active_contacts)):
        raise ConfigError(f"{run.path}: its contact set F = {s['active_contacts']} is not "
                          f"{list(active_contacts)}; a warm start needs the same set",
                          field="warm_start")
    looser = []
    if shift > START_TOL:
        looser.append(f"start pose {shift:.3g} rad away: the difference is faded out along "
                      f"the motion")
    mult = run.multipliers  # read and checked with the run (getup.io.run_fields)
    if mult is None:
        looser.append("no multipliers.npz: primal start only")
    elif not finite_multipliers(mult):
        looser.append("multipliers.npz holds non-finite values: primal start only")
        mult = None
    if s["strategy"]["forces"] != forces:
        looser.append(f"forces {s['strategy']['forces']} -> {forces}: contact forces from "
                      f"the run's trajectory, no multipliers")
        mult = None
    if np.max(np.abs(np.asarray(s["q_goal"]) - np.asarray(task.q_goal))) > START_TOL:
        looser.append("another goal pose: the end of the run is clipped into the goal box")
    for key in ("T", "N"):
        if s[key] != getattr(task, key):
            looser.append(f"{key} {s[key]} -> {getattr(task, key)}: interpolated in t / T")
    if s["model"] != _model_dict(model):
        looser.append("another body")
    return Neighbour(run.path, s, run.traj, mult, looser,
                     _problem_key(task, model, forces, active_contacts))


def _problem_key(task: Task, model: ModelParams, forces: str,
                 active_contacts: tuple[int, ...]) -> tuple:
    """What a neighbour is checked against (see :attr:`Neighbour.checked`)."""
    return (task.name, float(task.T), int(task.N), tuple(np.round(task.q_start, 9)),
            tuple(np.round(task.q_goal, 9)), forces, tuple(sorted(active_contacts)),
            tuple(sorted(_model_dict(model).items(), key=lambda kv: kv[0])))


def _model_dict(model: ModelParams) -> dict:
    from getup.io.records import as_dict

    return as_dict(model)


def start_from(nb: Neighbour, problem: Problem) -> tuple[dict, np.ndarray | None,
                                                         np.ndarray | None]:
    """The neighbour's trajectory and multipliers on ``problem``'s grid.

    Parameters
    ----------
    nb : Neighbour
    problem : Problem
        The final stage to start.

    Returns
    -------
    traj : dict of str to ndarray
        t, q, qd, u, fc on the new grid (normalised time t / T interpolated).
    lam_x, lam_g : ndarray or None
        Multipliers for IPOPT (scaled as the solver sees them), or None without them.
    """
    T_old = float(nb.summary["T"])
    T_new, N = problem.task.T, problem.N
    t_new = np.linspace(0.0, T_new, N + 1)
    s_old = np.asarray(nb.traj["t"]) / T_old
    s_new = t_new / T_new
    mid_old, mid_new = 0.5 * (s_old[1:] + s_old[:-1]), 0.5 * (s_new[1:] + s_new[:-1])
    rate = T_old / T_new  # d/dt of a path stretched in time
    q = resample(s_new, s_old, nb.traj["q"])
    q = q + (np.asarray(problem.task.q_start) - q[0]) * (1.0 - s_new)[:, None]
    traj = {"t": t_new, "q": q,
            "qd": resample(s_new, s_old, nb.traj["qd"]) * rate,
            "u": resample(mid_new, mid_old, nb.traj["u"]),
            "fc": resample(mid_new, mid_old, nb.traj["fc"])}
    m = nb.multipliers
    if m is None:
        return traj, None, None
    ratio = problem.h / float(m["h"])
    weight = problem.model.weight / float(m["weight"])
    times = {"q": s_new[1:], "qd": s_new[1:N - 1], "u": mid_new[1:], "fc": mid_new}
    Nold = m["lam_g"].shape[0]
    s_nodes = np.linspace(0.0, 1.0, Nold + 1)
    old_times = {"q": s_nodes[1:], "qd": s_nodes[1:Nold - 1],
                 "u": 0.5 * (s_nodes[2:] + s_nodes[1:-1]),
                 "fc": 0.5 * (s_nodes[1:] + s_nodes[:-1])}
    lam = {}
    for b in problem.layout.blocks:
        key = f"lam_{b.name}"
        if key in m and m[key].shape[0] == b.rows:
            lam[b.name] = resample(times[b.name], old_times[b.name], m[key].T).T * ratio
            if b.name == "fc":
                lam[b.name] = lam[b.name] * weight
        else:
            lam[b.name] = np.zeros((b.rows, b.cols))
    lam_x = problem.layout.join(lam, physical=False)
    rows = [name for name, r in problem.g_blocks.items() for _ in range(r)]
    lam_g = np.zeros(problem.lbg.size)
    if list(m["rows"]) == rows:
        scale = np.array([weight if r == "foot" else 1.0 for r in rows]) * ratio
        law = np.array([r == "law" for r in rows])
        scale[law] *= problem.form.contact.f0 / float(m["f0"])
        g = resample(mid_new, 0.5 * (s_nodes[1:] + s_nodes[:-1]), m["lam_g"]) * scale
        lam_g[:N * problem.nc] = g.ravel()
    return traj, lam_x, lam_g
