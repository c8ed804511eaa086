"""What a solve produced: one stage's record and the run's outcome (summary, trajectory,
warm start, logs, multipliers), with the run folder's writer."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from getup.io.runs import write_run
from getup.ocp.problem import Problem
from getup.solve.ipopt import SolveResult
from getup.solve.plan import Stage


@dataclass
class StageRecord:
    """One solved stage: its problem, solver result, physical trajectory and start point.

    ``start`` is the physical trajectory IPOPT was started from on this stage's grid: the
    initial guess, or the previous stage's solution interpolated
    (:func:`getup.solve.start.start_point`).
    """

    stage: Stage
    problem: Problem
    result: SolveResult
    traj: dict[str, np.ndarray]
    build_s: float
    jit: str
    start: dict[str, np.ndarray] = field(default_factory=dict)

    def summary(self) -> dict:
        """The stage's entry in ``summary.json`` (the format's keys first)."""
        r = self.result
        return {"name": self.stage.name, "status": r.status,
                "success": r.success, "iterations": r.iterations,
                "wall_s": self.build_s + r.build_s + r.solve_s, "objective": r.objective,
                "N": self.problem.N, "model": self.stage.dynamics, "contact": self.stage.contact,
                "hessian": self.stage.hessian, "n_variables": self.problem.n_variables,
                "n_constraints": self.problem.n_constraints,
                "build_s": self.build_s + r.build_s, "solve_s": r.solve_s, "eval_s": r.eval_s,
                "jit": self.jit, "ipopt": dict(self.stage.ipopt), "timings": r.timings,
                "mesh": self.stage.mesh, **self._mesh_summary()}

    def _mesh_summary(self) -> dict:
        """The free mesh's h range, s (empty for a uniform grid)."""
        if "h" not in self.traj:
            return {}
        return {"h_min": float(np.min(self.traj["h"])), "h_max": float(np.max(self.traj["h"]))}


@dataclass
class RunOutcome:
    """What a run produced: summary dict, final trajectory, optional warm start, IPOPT logs.

    Attributes
    ----------
    summary : dict
        ``summary.json`` of the run folder (the format's keys and more).
    traj : dict of str to ndarray
        ``trajectory.npz`` arrays (t, q, qd, u, P, fc, foot), SI units.
    warm : dict of str to ndarray or None
        ``warmstart.npz`` arrays (t, q, qd, u, P) of a multi-stage run.
    logs : list of str
        IPOPT's output of each stage.
    multipliers : dict of str to ndarray or None
        ``multipliers.npz``: the final stage's multipliers (:mod:`getup.solve.warm`).
    """

    summary: dict
    traj: dict[str, np.ndarray]
    warm: dict[str, np.ndarray] | None
    logs: list[str] = field(default_factory=list)
    multipliers: dict[str, np.ndarray] | None = None

    def write(self, path: str | Path, *, force: bool = False) -> Path:
        """Write the run folder (atomically, :func:`getup.io.runs.write_run`) with the logs.

        Returns the folder written, ``..`` and links resolved; raises
        :class:`getup.io.runs.RunDestinationError` for a place that may not be written.

        Parameters
        ----------
        path : str or Path
            The run folder.
        force : bool
            Replace an existing run folder.
        """
        logs = {f"ipopt-stage{i + 1}.log": log for i, log in enumerate(self.logs)}
        arrays = {"multipliers.npz": self.multipliers} if self.multipliers else None
        return write_run(path, self.summary, self.traj, self.warm, force=force, texts=logs,
                         arrays=arrays)

    @property
    def success(self) -> bool:
        """The run's ``summary["success"]``."""
        return bool(self.summary["success"])

    @property
    def interrupted(self) -> bool:
        """A Ctrl-C stopped the run (``summary["interrupted"]`` says where; the finished
        stages are kept)."""
        return "interrupted" in self.summary
