"""``getup check``: judge a run folder against the equations, independently of the planner.

The check reads only the run folder (through the run-folder reader) and shares no code with
the planner's model: the rigid-body dynamics come from Pinocchio, built from the run's own
``summary["model"]`` (:mod:`.body`), the contact law from the formula of
docs/conventions.md in NumPy (:mod:`.contact_law`), the foot rows from Pinocchio's joint-1
force (:mod:`.rows`), the data rows from NumPy (:mod:`.data_rows`). The package imports
only the standard library, NumPy, Pinocchio and the run-folder reader (and its names);
``tests/check/test_independent.py`` enforces it.

Each row reports its worst value against a stated tolerance (:data:`TOL`); information rows
(``CheckResult.info``) are reported and never fail.
"""

from __future__ import annotations

import math

from getup.check.data_rows import data_rows, read_bounds
from getup.check.result import CheckResult
from getup.check.rows import physics_rows
from getup.check.summary import SummaryError, read_body, read_law, read_margins
from getup.check.tolerances import TOL, bound_tolerances

__all__ = ["TOL", "CheckResult", "SummaryError", "check_run"]


def _active(value) -> tuple[int, ...]:
    """The set F of ``summary["active_contacts"]``: distinct integers in 1..5."""
    if not isinstance(value, list) or any(isinstance(i, bool) or not isinstance(i, int)
                                          or not 1 <= i <= 5 for i in value) \
            or len(set(value)) != len(value):
        raise SummaryError(f"summary.json: active_contacts: expected distinct contact "
                           f"numbers in 1..5, got {value!r}")
    return tuple(value)


def _horizon(value) -> float:
    """The horizon T of ``summary["T"]``, s: a finite positive number."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not (math.isfinite(value) and value > 0):
        raise SummaryError(f"summary.json: T: {value!r} is not a positive number of seconds")
    return float(value)


def _dynamic(stages) -> bool:
    """True when the final stage modelled the full dynamics, False when pseudo-static."""
    if stages is not None and not isinstance(stages, list):
        raise SummaryError(f"summary.json: stages: expected a list, got {stages!r}")
    last = (stages or [{}])[-1]
    model = last.get("model", "dynamic") if isinstance(last, dict) else None
    if model not in ("dynamic", "static"):
        raise SummaryError(f"summary.json: stages[-1].model: expected 'dynamic' or 'static', "
                           f"got {model!r}")
    return model == "dynamic"


def check_run(run) -> list[CheckResult]:
    """All rows of a run folder (see :data:`TOL`).

    Parameters
    ----------
    run : getup.io.runs.Run
        A run folder as read by the run-folder reader: ``summary`` (dict), ``traj`` (the
        ``trajectory.npz`` arrays, shapes of docs/conventions.md), ``warm`` (None without
        ``warmstart.npz``) and ``N``.

    Returns
    -------
    list of CheckResult
        Kinematic and dynamic (or pseudo-static) defects, foot reaction, contact law,
        non-penetration, friction cone, foot normal force, both centres of pressure, stored
        positions, then the data rows.

    Raises
    ------
    SummaryError
        A ``summary.json`` entry is missing, unknown or out of range (a RunFormatError).
    """
    s, traj = run.summary, run.traj
    body, law = read_body(s.get("model")), read_law(s.get("contact"))
    margins = read_margins(s.get("margins"))
    h = _horizon(s.get("T")) / run.N
    bounds = read_bounds(s.get("bounds", {}))
    rows = physics_rows(body, law, margins, traj, h, _active(s.get("active_contacts")),
                        _dynamic(s.get("stages")))
    rows += data_rows(s, traj, bounds, run.warm is not None, margins)
    tols = {**TOL, **bound_tolerances(bounds)}
    return [CheckResult(name, worst, tols[name], unit, info, detail)
            for name, worst, unit, info, detail in rows]
