"""The targets of the bench issue, checked from a bench's own ``getup.bench/1`` results.

:func:`target_rows` turns the results into one row per target: what was required, what
this bench measured, and whether it is met, not met, or cannot be judged from this bench
(a target whose cells were not run, or a bench of another problem than the paper's). The
section appears at the end of ``table.md``; nothing here runs a solve.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from .bench_table import ONE_STAGE, TWO_STAGE, load_bench_data, total_wall

TWO_STAGE_WALL_S = 3.0
"""A, F+C, 2S: wall seconds of the whole run, per task (problem construction included)."""
TABLE_WALL_S = 180.0
"""The whole 16-cell table with two jobs, s."""
OBJECTIVE_SLACK = 0.01
"""How far above 2S's final objective our own strategy's may end (relative)."""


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


def _paper_cells(cells: Sequence[dict]) -> TargetRow:
    paper = [c for c in cells if c["paper"] is not None]
    good = [c for c in paper if c["success"] and c["check_passed"]]
    bad = [f"{c['task']} {c['column']}" for c in paper if c not in good]
    measured = f"{len(good)} of {len(paper)}" + (f" (not: {', '.join(bad)})" if bad else "")
    ok = None if len(paper) < 16 else not bad
    return TargetRow("every one of the paper's 16 cells solves and passes `getup check`",
                     measured, _verdict(ok))


def _two_stage_wall(cells: Sequence[dict]) -> TargetRow:
    two = [c for c in cells if c["column"] == TWO_STAGE]
    walls = [(c, total_wall(c)) for c in two]
    slow = [c for c, w in walls if not (c["success"] and w is not None and w < TWO_STAGE_WALL_S)]
    return TargetRow(f"{TWO_STAGE} under {TWO_STAGE_WALL_S:g} s a task, construction included",
                     _join([f"{c['task']} {w:.2f} s" if w is not None else f"{c['task']} —"
                            for c, w in walls]),
                     _verdict(None if len(two) < 4 else not slow))


def _two_stage_iterations(cells: Sequence[dict]) -> TargetRow:
    its, over = [], []
    for c in cells:
        paper = c["paper"]
        if c["column"] != TWO_STAGE or not paper or paper["status"] != "solved":
            continue
        ours, theirs = c["iterations"][-1], paper["iterations"][-1]
        its.append(f"{c['task']} {ours} ({theirs})")
        if not c["success"] or ours > theirs:
            over.append(c["task"])
    return TargetRow(f"{TWO_STAGE}: dynamic stage within the paper's iterations (paper's "
                     "in brackets)", _join(its), _verdict(None if len(its) < 4 else not over))


def _reduction(results: dict) -> TargetRow:
    rows = results["two_stage_reductions"]
    parts, short = [], []
    for r in rows:
        ours, paper = r["reduction"], r["paper_reduction"]
        if ours is None or paper is None:
            continue
        parts.append(f"{r['task']} {100 * ours:.0f} % ({100 * paper:.0f} %)")
        if not r["both_solved"] or ours < paper:
            short.append(r["task"])
    return TargetRow(f"{TWO_STAGE} against {ONE_STAGE}: at least the paper's time reduction "
                     "(paper's in brackets)", _join(parts),
                     _verdict(None if len(parts) < 4 else not short))


def _table_wall(results: dict) -> TargetRow:
    """Met when all 16 paper cells ran with 2 jobs within the limit; a bench with more
    solves (other columns, repeats) that went over the limit is not judged."""
    cells, wall, jobs = results["cells"], results["wall_s"], results["jobs"]
    paper = sum(1 for c in cells if c["paper"] is not None)
    extra = len(cells) > paper or results["repeat"] > 1
    measured = (f"{wall:.1f} s for {len(cells)} cells x {results['repeat']} repeats "
                f"({paper} of them the paper's) with {jobs} jobs")
    if paper < 16 or jobs != 2:
        ok = None
    elif wall < TABLE_WALL_S:
        ok = True
    else:
        ok = None if extra else False
    return TargetRow(f"the 16-cell table under {TABLE_WALL_S:g} s with `--jobs 2`", measured,
                     _verdict(ok))


def _own_columns(cells: Sequence[dict]) -> list[TargetRow]:
    """Each column the paper does not have, against A, F+C, 2S task by task.

    Kept only if faster on every task, passing the check, with an objective at most
    OBJECTIVE_SLACK above 2S's (a lower objective is a better solution of the same problem).
    """
    two = {c["task"]: c for c in cells if c["column"] == TWO_STAGE}
    papers = {key for _, key in load_bench_data().paper}
    own = dict.fromkeys(c["column"] for c in cells if c["column"] not in papers)
    rows = []
    for column in own:
        parts, ok = [], bool(two)
        for c in (c for c in cells if c["column"] == column):
            ref = two.get(c["task"])
            if ref is None or not ref["success"]:
                ok = False
                continue
            ours, theirs = total_wall(c), total_wall(ref)
            rel = c["objective"][-1] / ref["objective"][-1] - 1.0
            parts.append(f"{c['task']} {ours:.2f} s ({theirs:.2f} s), objective {100 * rel:+.1f} %")
            ok = ok and bool(c["success"] and c["check_passed"] and ours < theirs
                             and rel <= OBJECTIVE_SLACK)
        rows.append(TargetRow(f"ours, {column}: faster than {TWO_STAGE} on every task (2S in "
                              f"brackets), passing the check, objective at most "
                              f"{100 * OBJECTIVE_SLACK:g} % above 2S's", "; ".join(parts),
                              _verdict(ok if parts else None)))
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
    if results["provenance"].get("overrides") or all(c["paper"] is None
                                                     for c in results["cells"]):
        return []
    cells = results["cells"]
    return [_paper_cells(cells), _two_stage_wall(cells), _two_stage_iterations(cells),
            _reduction(results), _table_wall(results),
            _determinism(results), *_own_columns(cells)]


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
