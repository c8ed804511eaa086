"""Rendering of the bench results: ``table.md``, ``table.csv`` and ``results.json``.

:func:`write_outputs` writes the three files from the ``getup.bench/1`` results that
:func:`getup.bench.results.bench_results` builds: our iterations and seconds beside the
paper's, cell by cell, then the machine, versions, where the time goes and the 2S vs 1S
time reduction.
"""

from __future__ import annotations

import csv
import json
import os
import statistics
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from getup.bench.claims import claims_markdown
from getup.bench.paper import load_bench_data
from getup.bench.results import paper_exclusions, total_wall


def _num(x: float | None) -> str:
    """Seconds for a table: 3 significant figures, no exponent."""
    if x is None:
        return "—"
    return f"{x:.0f}" if abs(x) >= 100 else f"{x:.1f}" if abs(x) >= 10 else f"{x:.2f}"


def _staged(values: Sequence[float | None], total: float | None, fmt) -> str:
    """``a+b = total`` for several stages, the total alone for one."""
    if len(values) <= 1:
        return fmt(total)
    return "+".join(fmt(v) for v in values) + f" = {fmt(total)}"


def _iters(cell: dict) -> str:
    its = cell["iterations"]
    text = _staged(its, sum(its), str) if its else "—"
    if not cell["deterministic"]:
        text += " (repeats: " + ", ".join(
            "+".join(map(str, r["iterations"])) for r in cell["repeats"]) + ")"
    return text


def _seconds(cell: dict) -> str:
    tw = cell["total_wall_s"]
    text = _staged(cell["wall_s"], tw["median"], _num)
    if len(cell["repeats"]) > 1 and tw["min"] is not None:
        text += f" ({_num(tw['min'])}-{_num(tw['max'])})"
    return text


def _paper(cell: dict) -> tuple[str, str]:
    p = cell["paper"]
    if p is None:
        return "—", "—"
    if p["status"] == "failed":
        return "failed", "failed"
    it, s = p["iterations"], p["seconds"]
    return _staged(it, sum(it), str), _staged(s, sum(s), lambda v: f"{v:g}")


def ratios(cell: dict) -> tuple[float | None, float | None]:
    """paper / ours for (seconds, iterations); None unless both solved the cell."""
    p = cell["paper"]
    if not (p and p["status"] == "solved" and cell["success"] and total_wall(cell)):
        return None, None
    its = sum(cell["iterations"])
    return sum(p["seconds"]) / total_wall(cell), (sum(p["iterations"]) / its if its else None)


def _ratio(r: float | None) -> str:
    return "—" if r is None else f"{_num(r)}×"


def _check(cell: dict) -> str:
    if cell["check_passed"] is None:
        return "—"
    return "pass" if cell["check_passed"] else "**FAIL**: " + ", ".join(cell["checks_failed"])


MD_HEADER = ("task", "strategy", "success / status", "iterations", "seconds",
             "paper it", "paper s", "paper/ours s", "paper/ours it", "check", "eval share",
             "report")


def md_row(cell: dict) -> str:
    """One row of table.md (the columns of :data:`MD_HEADER`)."""
    ok = "yes" if cell["success"] else "**no**"
    share = cell["eval_fraction"]
    r_s, r_it = ratios(cell)
    report = f"[report]({cell['report']})" if cell["report"] else "—"
    items = (cell["task"], cell["column"], f"{ok} {cell['status']}", _iters(cell),
             _seconds(cell), *_paper(cell), _ratio(r_s), _ratio(r_it), _check(cell),
             "—" if share is None else f"{100 * share:.0f} %", report)
    return "| " + " | ".join(items) + " |"


def _where_time_goes(results: dict) -> str:
    cells = [c for c in results["cells"] if c["eval_fraction"] is not None]
    shares = sorted(100 * c["eval_fraction"] for c in cells)
    builds = [sum(filter(None, c["build_s"])) / total_wall(c) for c in cells if total_wall(c)]
    g = results["graph_nodes"]
    fewer = 100 * (1 - g["defect_static"] / g["defect_full"])
    fewer_terms = 100 * (1 - g["terms_compressed"] / g["terms_reference"])
    text = "### Where the time goes\n\n"
    if shares:
        text += (f"Function and derivative evaluations (CasADi: f, g, their Jacobian and the "
                 f"Lagrangian Hessian) take {shares[0]:.0f}-{shares[-1]:.0f} % (median "
                 f"{statistics.median(shares):.0f} %) of IPOPT's solve time; the rest is "
                 f"IPOPT's own work (the sparse linear solves, line search). Building the "
                 f"NLPs (graph expansion, derivatives) takes a median "
                 f"{100 * statistics.median(builds):.0f} % of a run. ")
    return text + (
        f"Expression-graph nodes of one interval's dynamics: the midpoint defect (6) has "
        f"{g['defect_full']} nodes with the full dynamics and {g['defect_static']} with the "
        f"pseudo-static model (8), {fewer:.0f} % fewer (the paper: about 90 % fewer); B, C, G "
        f"in the compressed form have {g['terms_compressed']} nodes against "
        f"{g['terms_reference']} by AD of the Lagrangian, {fewer_terms:.0f} % fewer.\n")


def _pct(r: float | None) -> str:
    return "—" if r is None else f"{100 * r:.0f} %"


def _reductions(results: dict) -> str:
    rows = results["two_stage_reductions"]
    if not rows:
        return ""
    claims = load_bench_data().claims
    lines = [f"### Two-stage vs one-stage ({claims.two_stage} against {claims.one_stage}, "
             "whole-run "
             "seconds)\n", "| task | 1S s | 2S s | reduction | paper's reduction | both solved |",
             "|---|---|---|---|---|---|"]
    lines += [f"| {r['task']} | {_num(r['one_stage_s'])} | {_num(r['two_stage_s'])} | "
              f"{_pct(r['reduction'] if r['both_solved'] else None)} | "
              f"{_pct(r['paper_reduction'])} | "
              f"{'yes' if r['both_solved'] else 'no'} |" for r in rows]
    return "\n".join(lines) + "\n"


def _against_one_stage(results: dict) -> str:
    """Every column's whole-run time as a fraction of the one-stage column's, task by task,
    with its fine-grid iterations and its objective against the task's best column."""
    one = load_bench_data().claims.one_stage
    cells = results["cells"]
    by = {(c["task"], c["column"]): c for c in cells}
    rows = []
    for task in dict.fromkeys(c["task"] for c in cells):
        ref = by.get((task, one))
        solved = [c for c in cells if c["task"] == task and c["success"] and c["objective"]]
        best = min((c["objective"][-1] for c in solved), default=None)
        for c in (c for c in cells if c["task"] == task):
            t, t1 = total_wall(c), total_wall(ref) if ref and ref["success"] else None
            ok = c["success"] and c["objective"]
            ratio = f"{t / t1:.2f}" if ok and t and t1 else "—"
            vs = f"{100 * (c['objective'][-1] / best - 1):+.1f} %" if ok and best else "—"
            last = str(c["iterations"][-1]) if c["iterations"] else "—"
            rows.append(f"| {task} | {c['column']} | {_num(t)} | {ratio} | {last} | {vs} |")
    if not rows:
        return ""
    return "\n".join([f"### Every column against {one} (whole-run seconds of this bench)\n",
                      f"| task | column | s | / {one} | final-stage it | objective vs best |",
                      "|---|---|---|---|---|---|", *rows]) + "\n"


def _bench_paragraph(results: dict) -> str:
    p, n = results["provenance"], len(results["cells"])
    stop = "; INTERRUPTED" if results.get("interrupted") else ""
    return (f"Bench: {n} cells (tasks × strategies = {len(p['tasks'])} × "
            f"{len(p['strategies'])}, repeat {results['repeat']}), wall time "
            f"{results['wall_s']:.1f} s with "
            f"{results['jobs']} job{'' if results['jobs'] == 1 else 's'} (each solve its own "
            f"process, OMP_NUM_THREADS=1){stop}; "
            f"`{p['command']}`, source {p.get('git') or 'unknown'}{_changed(p)}.\n\n")


def _changed(p: dict) -> str:
    """A warning when the source tree changed while the bench ran."""
    end = p.get("git_end")
    return f" (**changed during the bench**, to {end})" if end and end != p.get("git") else ""


def _not_the_papers(p: dict) -> str:
    """Why the paper's columns are empty when the bench changed the problem."""
    reasons = paper_exclusions(p.get("tasks", []), p.get("overrides", []), p.get("model"))
    if not reasons:
        return ""
    return (f"The paper's columns are empty: {', '.join(reasons)} changes the problem the "
            "paper solved (T1-T4 at N = 100, T = 5 s), so its numbers are not comparable.\n\n")


def md_notes(results: dict) -> str:
    """The text under the table: bench, machine, versions, where the time goes, 2S vs 1S."""
    p, setup = results["provenance"], results.get("paper_setup", {})
    return (_bench_paragraph(results)
            + f"Machine: {p['platform']}, {p['cpu']}, {p['cpu_count']} CPUs; Python "
            f"{p['python']}. Versions: getup {p['getup']}, CasADi {p['casadi']}, IPOPT "
            f"{p['ipopt']}, linear solver {p['linear_solver']}. The paper: "
            f"{setup.get('machine', '?')}, {setup.get('solver', '?')}, CPU seconds.\n\n"
            "Seconds: wall seconds, median over repeats, per stage (building that stage's "
            "NLP and solving it) `=` the whole run including problem construction, (min-max) "
            "of the whole run when repeat > 1. Ratios paper/ours only where both solve the "
            "cell. Eval share: evaluation time / IPOPT's solve time.\n\n"
            + _not_the_papers(p)
            + _where_time_goes(results) + "\n" + _reductions(results)
            + "\n" + _against_one_stage(results) + "\n" + claims_markdown(results))


def table_markdown(results: dict) -> str:
    """The whole table.md: our numbers beside the paper's, then :func:`md_notes`."""
    lines = ["# getup bench: the paper's Table II, reproduced\n",
             "| " + " | ".join(MD_HEADER) + " |", "|" + "---|" * len(MD_HEADER)]
    lines += [md_row(c) for c in results["cells"]]
    return "\n".join(lines) + "\n\n" + md_notes(results)


def _join(values: Sequence[float] | None) -> str:
    return "+".join(f"{x:g}" for x in values) if values else ""


def csv_row(cell: dict) -> dict[str, Any]:
    """One row of table.csv; per-stage lists are joined with '+' (e.g. ``118+66``)."""
    p, tw = cell["paper"] or {}, cell["total_wall_s"]
    r_s, r_it = ratios(cell)
    return {"task": cell["task"], "strategy": cell["column"], **cell["strategy"],
            "success": cell["success"], "status": cell["status"],
            "iterations": _join(cell["iterations"]), "iterations_total": sum(cell["iterations"]),
            "wall_s": _join([x for x in cell["wall_s"] if x is not None]),
            "total_wall_s_median": tw["median"], "total_wall_s_min": tw["min"],
            "total_wall_s_max": tw["max"], "eval_s": cell["eval_s"],
            "eval_fraction": cell["eval_fraction"], "check_passed": cell["check_passed"],
            "paper_status": p.get("status", ""), "paper_iterations": _join(p.get("iterations")),
            "paper_seconds": _join(p.get("seconds")), "ratio_seconds": r_s,
            "ratio_iterations": r_it, "deterministic": cell["deterministic"],
            "report": cell["report"] or "", "run": cell["run"]}


def write_outputs(results: dict, out: Path) -> list[Path]:
    """Write ``results.json``, ``table.csv`` and ``table.md`` into ``out``; returns the paths.

    Parameters
    ----------
    results : dict
        The ``getup.bench/1`` results (:func:`getup.bench.results.bench_results`).
    out : Path
        The bench folder DIR, made if missing.
    """
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / "results.json", out / "table.csv", out / "table.md"]
    tmp = paths[0].with_suffix(".json.tmp")
    tmp.write_text(json.dumps(results, indent=2))
    os.replace(tmp, paths[0])
    rows = [csv_row(c) for c in results["cells"]]
    with paths[1].open("w", newline="") as fh:
        # A column given as a plan path adds a plan_file key: take the union of all keys.
        fields = list(dict.fromkeys(key for row in rows for key in row))
        writer = csv.DictWriter(fh, fieldnames=fields, restval="")
        writer.writeheader()
        writer.writerows(rows)
    paths[2].write_text(table_markdown(results))
    return paths
