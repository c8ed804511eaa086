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

from pathlib import Path

from getup.check.data_rows import data_rows, read_bounds
from getup.check.result import CheckResult
from getup.check.rows import physics_rows
from getup.check.summary import SummaryError, read_body, read_law, read_margins
from getup.check.tolerances import TOL, bound_tolerances
from getup.io.run_fields import active_contacts, final_dynamic, horizon
from getup.io.runs import Run, as_run

__all__ = ["TOL", "CheckResult", "SummaryError", "check_run"]


def check_run(run: Run | str | Path) -> list[CheckResult]:
    """All rows of a run folder (see :data:`TOL`).

    Parameters
    ----------
    run : getup.io.runs.Run, str or Path
        A run folder's path, or a run as read by the run-folder reader (``summary``,
        ``traj``, ``warm``, ``N``), checked again by it (:func:`getup.io.runs.as_run`).

    Returns
    -------
    list of CheckResult
        Kinematic and dynamic (or pseudo-static) defects, foot reaction, contact law,
        non-penetration, friction cone, foot normal force, both centres of pressure, stored
        positions, then the data rows.

    Raises
    ------
    RunFormatError
        What the run-folder reader refuses (:func:`getup.io.runs.read_run`), e.g. a
        :class:`SummaryError` for a ``summary.json`` entry missing, unknown or out of range.
    """
    run = as_run(run)
    s, traj = run.summary, run.traj
    body, law = read_body(s.get("model")), read_law(s.get("contact"))
    margins = read_margins(s.get("margins"))
    h = horizon(s.get("T")) / run.N
    bounds = read_bounds(s.get("bounds", {}))
    rows = physics_rows(body, law, margins, traj, h, active_contacts(s.get("active_contacts")),
                        final_dynamic(s.get("stages")))
    rows += data_rows(s, traj, bounds, run.warm is not None, margins)
    tols = {**TOL, **bound_tolerances(bounds)}
    return [CheckResult(name, worst, tols[name], unit, info, detail)
            for name, worst, unit, info, detail in rows]
