"""Solving: IPOPT (:mod:`~getup.solve.ipopt`, the one module that calls ``nlpsol``), stage
plans and strategies, the runner that folds a plan over its stages, equilibrium poses.

Its public names (loaded on first use, :mod:`getup._lazy`): strategies and stage plans, the
overrides of the body and the laws, equilibrium poses, the runner, re-planning from a
neighbour, and :func:`setup_solve` (what ``getup solve`` does).
"""

from __future__ import annotations

from getup._lazy import lazy_names

_API = {
    "getup.solve.plan": ("DEFAULT_PLAN", "FORCES", "CONTACTS", "Strategy", "StagePlan",
                         "load_plan", "load_strategy", "plan_names"),
    "getup.solve.overrides": ("MODEL_PREFIX", "CONTACT_PREFIX", "all_keys", "model_keys",
                              "contact_keys", "split_overrides", "apply_model", "apply_contact"),
    "getup.solve.poses": ("task_poses", "pose_line"),
    "getup.solve.runner": ("solve_task",),
    "getup.solve.outcome": ("RunOutcome",),
    "getup.solve.warm": ("Neighbour", "load_neighbour"),
    "getup.solve.setup": ("SolveSetup", "setup_solve", "input_files", "result_line", "stage_line",
                          "pose_warnings"),
}
"""The modules of the public names, and the names each defines."""

__all__ = sorted(name for names in _API.values() for name in names)

__getattr__, __dir__ = lazy_names(__name__, _API)
