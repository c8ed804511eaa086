"""The paper's claims about its Table II, checked on a bench's own ``getup.bench/1`` results.

:func:`claim_rows` gives one row per claim: what the paper says, what this bench measured,
and whether this machine confirms it ('met'), contradicts it ('not met'), or cannot tell
('not judged': the bench lacks the cells, or solved another problem than the paper's).
The section ends ``table.md``; nothing here runs a solve.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from getup.bench.paper import BenchData, load_bench_data
from getup.bench.results import total_wall


@dataclass(frozen=True)
class ClaimRow:
    """One claim: the paper's words, what this bench measured, and the verdict.

    Attributes
    ----------
    claim, measured : str
    verdict : {'met', 'not met', 'not judged'}
    """

    claim: str
    measured: str
    verdict: str


def _verdict(ok: bool | None) -> str:
    return "not judged" if ok is None else ("met" if ok else "not met")


def _join(parts: Sequence[str], sep: str = ", ") -> str:
    return sep.join(parts) if parts else "no such cells in this bench"


def _tasks(data: BenchData) -> list[str]:
    return list(dict.fromkeys(task for task, _ in data.paper))


def _by(cells: Sequence[dict]) -> dict[tuple[str, str], dict]:
    return {(c["task"], c["column"]): c for c in cells}


def _solved(cell: dict | None) -> bool:
    return bool(cell and cell["success"] and cell["iterations"])


def _paper_cells(cells: Sequence[dict], data: BenchData) -> ClaimRow:
    by = _by(cells)
    solved = [k for k, p in data.paper.items() if p.status == "solved"]
    present = [k for k in solved if k in by]
    bad = [f"{t} {c}" for t, c in present if not (_solved(by[t, c]) and by[t, c]["check_passed"])]
    failed = [f"{t} {c} {'solves' if _solved(by.get((t, c))) else 'fails'} here"
              for (t, c), p in data.paper.items() if p.status == "failed" and (t, c) in by]
    measured = f"{len(present) - len(bad)} of {len(present)}"
    measured += f" (not: {', '.join(bad)})" if bad else ""
    measured += f"; the paper's failed cells: {', '.join(failed)}" if failed else ""
    ok = None if len(present) < len(solved) else not bad
    return ClaimRow(f"every one of the {len(solved)} cells the paper solved solves and passes "
                    "`getup check`", measured, _verdict(ok))


def _augmented_robust(cells: Sequence[dict], data: BenchData) -> ClaimRow:
    by, c = _by(cells), data.claims
    tasks = [t for t in _tasks(data) if (t, c.augmented) in by]
    word = {True: "solves", False: "fails"}
    parts = [f"{t} A {word[_solved(by[t, c.augmented])]}"
             + (f", E {word[_solved(by[t, c.embedded])]}" if (t, c.embedded) in by else "")
             for t in tasks]
    failed = [t for t in tasks if not _solved(by[t, c.augmented])]
    ok = None if len(tasks) < len(_tasks(data)) else not failed
    return ClaimRow(f"scheme A is robust: {c.augmented} solves every task ({c.embedded} fails "
                    "some in the paper)", _join(parts), _verdict(ok))


def _relative(a: dict, b: dict) -> float:
    return a["objective"][-1] / b["objective"][-1] - 1.0


def _same_objective(cells: Sequence[dict], data: BenchData, col: str, ref: str,
                    claim: str) -> ClaimRow:
    """Where both columns solve, their final objectives agree within ``same_objective``."""
    by, tol = _by(cells), data.claims.same_objective
    parts, bad = [], []
    for task in _tasks(data):
        a, b = by.get((task, col)), by.get((task, ref))
        if not (_solved(a) and _solved(b)):
            continue
        rel = _relative(a, b)
        parts.append(f"{task} {100 * rel:+.1f} %")
        if abs(rel) > tol:
            bad.append(task)
    return ClaimRow(f"{claim} (final objectives within {100 * tol:g} %)", _join(parts),
                    _verdict(None if not parts else not bad))


def _fc_better(cells: Sequence[dict], data: BenchData) -> ClaimRow:
    """F+C needs fewer iterations and less time than F, on the tasks where the paper says so."""
    by, c = _by(cells), data.claims
    parts, claimed, bad, missing = [], [], [], False
    for task in _tasks(data):
        pf, pfc = data.paper.get((task, c.augmented)), data.paper.get((task, c.one_stage))
        if not (pf and pfc and pf.status == pfc.status == "solved"):
            continue
        paper_says = (sum(pfc.iterations) < sum(pf.iterations)
                      and sum(pfc.seconds) < sum(pf.seconds))
        f, fc = by.get((task, c.augmented)), by.get((task, c.one_stage))
        if f is None or fc is None:
            missing = missing or paper_says
            continue
        if not (_solved(f) and _solved(fc)):
            parts.append(f"{task} —")
            bad += [task] if paper_says else []
            continue
        its = (sum(fc["iterations"]), sum(f["iterations"]))
        secs = (total_wall(fc), total_wall(f))
        parts.append(f"{task} {its[0]} / {its[1]} it, {secs[0]:.2f} / {secs[1]:.2f} s"
                     + ("" if paper_says else " (the paper's exception)"))
        if paper_says:
            claimed.append(task)
            if not (its[0] < its[1] and secs[0] < secs[1]):
                bad.append(task)
    ok = None if missing or not claimed else not bad
    return ClaimRow(f"F+C takes fewer iterations and less time than F ({c.one_stage} / "
                    f"{c.augmented}), on the tasks where the paper found so", _join(parts),
                    _verdict(ok))


def _time_reduction(results: dict, data: BenchData) -> ClaimRow:
    least, c = data.claims.time_reduction, data.claims
    parts, short = [], []
    for r in results["two_stage_reductions"]:
        ours, paper = r["reduction"], r["paper_reduction"]
        if ours is None or not r["both_solved"]:  # crashed, timed out or failed: no time
            parts.append(f"{r['task']} —" + ("" if paper is None else f" ({100 * paper:.0f} %)"))
            short.append(r["task"])
            continue
        parts.append(f"{r['task']} {100 * ours:.0f} %"
                     + ("" if paper is None else f" ({100 * paper:.0f} %)"))
        if ours < least:
            short.append(r["task"])
    judged = len(results["two_stage_reductions"]) >= len(_tasks(data))
    return ClaimRow(f"{c.two_stage} cuts the whole-run time of {c.one_stage} by at least "
                    f"{100 * least:.0f} % on every task (the paper's in brackets)", _join(parts),
                    _verdict(not short if judged else None))


def _iteration_reduction(cells: Sequence[dict], data: BenchData) -> ClaimRow:
    by, c, least = _by(cells), data.claims, data.claims.iteration_reduction
    parts, short, missing = [], [], False
    for task in _tasks(data):
        one, two = by.get((task, c.one_stage)), by.get((task, c.two_stage))
        if one is None or two is None:
            missing = True
            continue
        if not (_solved(one) and _solved(two)):
            parts.append(f"{task} —")
            short.append(task)
            continue
        cut = 1.0 - two["iterations"][-1] / sum(one["iterations"])
        parts.append(f"{task} {100 * cut:.0f} % ({two['iterations'][-1]} against "
                     f"{sum(one['iterations'])})")
        if cut < least:
            short.append(task)
    return ClaimRow(f"{c.two_stage} cuts the iterations with dynamic constraints of "
                    f"{c.one_stage} by at least {100 * least:.0f} % on every task",
                    _join(parts), _verdict(None if missing else not short))


def _default_strategy(cells: Sequence[dict], data: BenchData) -> ClaimRow:
    """getup's default strategy makes the two-stage claim on every task: time, objective,
    fine-grid iterations (bench.toml's ``ours*`` keys)."""
    by, c = _by(cells), data.claims
    parts, bad, missing = [], [], False
    for task in _tasks(data):
        ours, one = by.get((task, c.ours)), by.get((task, c.one_stage))
        if ours is None or one is None:
            missing = True
            continue
        if not (_solved(ours) and _solved(one) and ours["check_passed"]):
            parts.append(f"{task} —")
            bad.append(task)
            continue
        solved = [x for (t, _), x in by.items() if t == task and _solved(x)]
        best = min(solved, key=lambda x: x["objective"][-1])
        ratio, rel = total_wall(ours) / total_wall(one), _relative(ours, best)
        fine = ours["iterations"][-1]
        of_best = "" if best is ours else f" of {best['column']}"
        worse = _relative(one, ours)  # > same_objective: the one-stage solve ends elsewhere
        limit = 1.0 if worse > c.same_objective else c.ours_time_ratio
        at_quality = (f" (at quality: {c.one_stage} ends {100 * worse:+.1f} %)"
                      if limit == 1.0 else "")
        parts.append(f"{task} {ratio:.2f} x{at_quality}, {100 * rel:+.1f} %{of_best}, {fine} it")
        if ratio > limit or rel > c.same_objective or fine > c.ours_fine_iterations:
            bad.append(task)
    return ClaimRow(f"getup's default {c.ours} makes the claim on every task: at most "
                    f"{c.ours_time_ratio:g} x the whole-run time of {c.one_stage} (at quality "
                    f"where {c.one_stage} ends more than {100 * c.same_objective:g} % above it: "
                    f"lower, in at most its time), an objective "
                    f"at most {100 * c.same_objective:g} % above the best column's, at most "
                    f"{c.ours_fine_iterations} fine-grid iterations",
                    _join(parts, "; "),
                    _verdict(None if missing else not bad))


def claim_rows(results: dict) -> list[ClaimRow]:
    """The paper's claims against ``results``; empty for a bench of another problem (an
    override, another body, or none of the paper's cells)."""
    prov = results["provenance"]
    if prov.get("overrides") or prov.get("model") or all(c["paper"] is None
                                                         for c in results["cells"]):
        return []
    cells, data = results["cells"], load_bench_data()
    c = data.claims
    return [
        _paper_cells(cells, data),
        _augmented_robust(cells, data),
        _same_objective(cells, data, c.embedded, c.augmented,
                        f"where {c.embedded} and {c.augmented} both solve, they end at the "
                        "same trajectory"),
        _fc_better(cells, data),
        _time_reduction(results, data),
        _iteration_reduction(cells, data),
        _same_objective(cells, data, c.two_stage, c.one_stage,
                        f"{c.two_stage} ends at the trajectory of {c.one_stage}"),
    ] + ([_default_strategy(cells, data)] if c.ours else [])


def claims_markdown(results: dict) -> str:
    """The ``### The paper's claims`` section of table.md ('' when there is nothing to judge)."""
    rows = claim_rows(results)
    if not rows:
        return ""
    lines = ["### The paper's claims, checked on this machine\n",
             "| the paper's claim | this bench | verdict |", "|---|---|---|"]
    for r in rows:
        verdict = f"**{r.verdict}**" if r.verdict == "not met" else r.verdict
        lines.append(f"| {r.claim} | {r.measured} | {verdict} |")
    return "\n".join(lines) + "\n"
