"""The targets of the bench issue, checked from a bench's own ``getup.bench/1`` results.

:func:`target_rows` turns the results into one row per target: what was required, what
this bench measured, and whether it is met, not met, or cannot be judged from this bench
(a target whose cells were not run, or a bench of another problem than the paper's). The
section appears at the end of ``table.md``; nothing here runs a solve.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from getup.bench.paper import BenchData, load_bench_data
from getup.bench.results import total_wall


@dataclass(frozen=True)
class TargetRow:
    """One target: its text, what this bench measured, and the verdict.

    Attributes
    ----------
    target, measured : str
    verdict : {'met', 'not met', 'not judged'}
    """

    target: str
    measured: str
    verdict: str


def _verdict(ok: bool | None) -> str:
    return "not judged" if ok is None else ("met" if ok else "not met")


def _join(parts: Sequence[str]) -> str:
    return ", ".join(parts) if parts else "no such cells in this bench"


def _n_tasks(data: BenchData) -> int:
    """Number of tasks in the paper's table (a target needing every task needs this many)."""
    return len({task for task, _ in data.paper})


def _paper_cells(cells: Sequence[dict], data: BenchData) -> TargetRow:
    paper = [c for c in cells if c["paper"] is not None]
    good = [c for c in paper if c["success"] and c["check_passed"]]
    bad = [f"{c['task']} {c['column']}" for c in paper if c not in good]
    measured = f"{len(good)} of {len(paper)}" + (f" (not: {', '.join(bad)})" if bad else "")
    ok = None if len(paper) < len(data.paper) else not bad
    return TargetRow(f"every one of the paper's {len(data.paper)} cells solves and passes "
                     "`getup check`", measured, _verdict(ok))


def _two_stage_wall(cells: Sequence[dict], data: BenchData) -> TargetRow:
    column, limit = data.targets.two_stage, data.targets.two_stage_wall_s
    two = [c for c in cells if c["column"] == column]
    walls = [(c, total_wall(c)) for c in two]
    slow = [c for c, w in walls if not (c["success"] and w is not None and w < limit)]
    return TargetRow(f"{column} under {limit:g} s a task, construction included",
                     _join([f"{c['task']} {w:.2f} s" if w is not None else f"{c['task']} —"
                            for c, w in walls]),
                     _verdict(None if len(two) < _n_tasks(data) else not slow))


def _two_stage_iterations(cells: Sequence[dict], data: BenchData) -> TargetRow:
    column = data.targets.two_stage
    its, over = [], []
    for c in cells:
        paper = c["paper"]
        if c["column"] != column or not paper or paper["status"] != "solved":
            continue
        theirs = paper["iterations"][-1]
        ours = c["iterations"][-1] if c["iterations"] else None  # none: crashed, timed out
        its.append(f"{c['task']} {'—' if ours is None else ours} ({theirs})")
        if not c["success"] or ours is None or ours > theirs:
            over.append(c["task"])
    return TargetRow(f"{column}: dynamic stage within the paper's iterations (paper's "
                     "in brackets)", _join(its),
                     _verdict(None if len(its) < _n_tasks(data) else not over))


def _reduction(results: dict, data: BenchData) -> TargetRow:
    rows = results["two_stage_reductions"]
    parts, short = [], []
    for r in rows:
        ours, paper = r["reduction"], r["paper_reduction"]
        if paper is None:  # not the paper's problem
            continue
        if ours is None or not r["both_solved"]:  # crashed, timed out or failed: no time
            parts.append(f"{r['task']} — ({100 * paper:.0f} %)")
            short.append(r["task"])
            continue
        parts.append(f"{r['task']} {100 * ours:.0f} % ({100 * paper:.0f} %)")
        if ours < paper:
            short.append(r["task"])
    t = data.targets
    return TargetRow(f"{t.two_stage} against {t.one_stage}: at least the paper's time "
                     "reduction (paper's in brackets)", _join(parts),
                     _verdict(None if len(parts) < _n_tasks(data) else not short))


def _table_wall(results: dict, data: BenchData) -> TargetRow:
    """Met when all the paper's cells ran with ``table_jobs`` jobs within the limit; a bench
    with more solves (other columns, repeats) that went over the limit is not judged."""
    limit, n_jobs, n_cells = data.targets.table_wall_s, data.targets.table_jobs, len(data.paper)
    cells, wall, jobs = results["cells"], results["wall_s"], results["jobs"]
    paper = sum(1 for c in cells if c["paper"] is not None)
    extra = len(cells) > paper or results["repeat"] > 1
    measured = (f"{wall:.1f} s for {len(cells)} cells x {results['repeat']} repeats "
                f"({paper} of them the paper's) with {jobs} jobs")
    if paper < n_cells or jobs != n_jobs:
        ok = None
    elif wall < limit:
        ok = True
    else:
        ok = None if extra else False
    return TargetRow(f"the {n_cells}-cell table under {limit:g} s with `--jobs {n_jobs}`",
                     measured, _verdict(ok))


def _own_columns(cells: Sequence[dict], data: BenchData) -> list[TargetRow]:
    """Each column the paper does not have, against the two-stage column task by task.

    Kept only if faster on every task, passing the check, with an objective at most
    ``objective_slack`` above 2S's (a lower objective is a better solution of the same
    problem).
    """
    column, slack = data.targets.two_stage, data.targets.objective_slack
    two = {c["task"]: c for c in cells if c["column"] == column}
    papers = {key for _, key in data.paper}
    own = dict.fromkeys(c["column"] for c in cells if c["column"] not in papers)
    rows = []
    for own_column in own:
        parts, failed, missing = [], False, False
        for c in (c for c in cells if c["column"] == own_column):
            ref = two.get(c["task"])
            if ref is None:  # no 2S cell of this task in the bench: nothing to compare
                missing = True
                continue
            if not ref["success"]:
                parts.append(f"{c['task']}: no {column} solution to compare with")
                failed = True
                continue
            ours, theirs = total_wall(c), total_wall(ref)
            if not (c["success"] and c["objective"] and ours is not None):
                parts.append(f"{c['task']} {c['status']}")  # crashed, timed out or failed
                failed = True
                continue
            rel = c["objective"][-1] / ref["objective"][-1] - 1.0
            parts.append(f"{c['task']} {ours:.2f} s ({theirs:.2f} s), objective {100 * rel:+.1f} %")
            failed = failed or not (c["check_passed"] and ours < theirs and rel <= slack)
        ok = False if failed else (None if missing or not parts else True)
        rows.append(TargetRow(f"ours, {own_column}: faster than {column} on every task (2S "
                              f"in brackets), passing the check, objective at most "
                              f"{100 * slack:g} % above 2S's", "; ".join(parts),
                              _verdict(ok)))
    return rows


def _determinism(results: dict) -> TargetRow:
    cells = results["cells"]
    if results["repeat"] < 2:
        return TargetRow("identical iterations when a cell runs twice", "one repeat only",
                         "not judged")
    odd = [f"{c['task']} {c['column']}" for c in cells if not c["deterministic"]]
    return TargetRow("identical iterations when a cell runs twice",
                     f"{len(cells) - len(odd)} of {len(cells)} cells"
                     + (f" (not: {', '.join(odd)})" if odd else ""), _verdict(not odd))


def target_rows(results: dict) -> list[TargetRow]:
    """The issue's targets against ``results``; empty for a bench of another problem (with
    ``--set``, or without any of the paper's cells)."""
    prov = results["provenance"]
    if prov.get("overrides") or prov.get("model") or all(c["paper"] is None
                                                         for c in results["cells"]):
        return []
    cells, data = results["cells"], load_bench_data()
    return [_paper_cells(cells, data), _two_stage_wall(cells, data),
            _two_stage_iterations(cells, data), _reduction(results, data),
            _table_wall(results, data), _determinism(results), *_own_columns(cells, data)]


def targets_markdown(results: dict) -> str:
    """The ``### Targets`` section of table.md ('' when there is nothing to judge)."""
    rows = target_rows(results)
    if not rows:
        return ""
    lines = ["### Targets of the bench issue\n", "| target | this bench | verdict |",
             "|---|---|---|"]
    for r in rows:
        verdict = f"**{r.verdict}**" if r.verdict == "not met" else r.verdict
        lines.append(f"| {r.target} | {r.measured} | {verdict} |")
    return "\n".join(lines) + "\n"
