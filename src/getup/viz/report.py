"""One self-contained HTML report of one or several runs (opens from file://, no network).

Contents, with stable element ids: the summary table (``#summary-table``, one row per run),
for several runs a side-by-side comparison (``#comparison-table``, one column per run),
the stick-figure player (``#animation``, ``#play-button``, ``#time-slider``, see
:mod:`getup.viz.player`), the figures of :mod:`getup.viz.plots` inlined as base64 PNG
(``<img class="figure">``), a run's simulations when it has any (:mod:`getup.viz.sim_report`)
and the provenance of each run.
"""

from __future__ import annotations

import base64
import datetime
import html
import io
import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np

from getup._version import __version__
from getup.io.names import JOINT_NAMES
from getup.io.outputs import REPORT, check_output, write_file
from getup.io.runs import Run
from getup.viz.common import (
    CONTACT_NAMES,
    active_contacts,
    contact_on,
    exact_cop,
    foot_geometry,
    on_intervals,
    run_title,
)
from getup.viz.player import player_data, player_html, standalone_html
from getup.viz.plots import DPI, make_figures
from getup.viz.sim_report import simulations_section

matplotlib.use("Agg")
import matplotlib.pyplot as plt

REPORT_CSS = """
table { border-collapse: collapse; margin: 0.5em 0 1.2em; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #eef3f8; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.ok { color: #1a7f37; font-weight: bold; }
.fail { color: #b42318; font-weight: bold; }
img.figure { max-width: 100%; border: 1px solid #ddd; margin: 0.4em 0; display: block; }
pre { background: #f6f6f6; padding: 0.5em; overflow-x: auto; font-size: 0.85em; }
"""

MISSING = "\u2014"


def _esc(value: Any) -> str:
    return html.escape(str(value))


def _fmt(value: Any, digits: int = 4) -> str:
    """A number with ``digits`` significant digits, anything else as text, None as a dash."""
    if value is None:
        return MISSING
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int | float | np.floating | np.integer):
        return f"{float(value):.{digits}g}"
    return str(value)


def _stage_sum(stages: list[dict], key: str, total: Any, digits: int) -> str:
    """``"a + b = total"`` over the stages, or the single value."""
    parts = [_fmt(s.get(key), digits) for s in stages]
    if len(parts) <= 1:
        return parts[0] if parts else _fmt(total, digits)
    return " + ".join(parts) + f" = {_fmt(total, digits)}"


def provenance_value(run: Run, name: str) -> str:
    """A version from ``summary["provenance"]``: key ``name``, ``name_version`` or
    ``versions[name]``; a dash if absent.

    Parameters
    ----------
    run : Run
    name : str
        The package, e.g. ``"casadi"``.
    """
    prov = run.summary.get("provenance", {})
    for value in (prov.get(name), prov.get(f"{name}_version"),
                  (prov.get("versions") or {}).get(name)):
        if value is not None:
            return str(value)
    return MISSING


def _success_cell(value: Any) -> str:
    return f'<td class="{"ok" if value else "fail"}">{_fmt(bool(value))}</td>'


SUMMARY_COLUMNS = ("run", "task", "forces", "contacts", "stages", "F", "margins", "status",
                   "success",
                   "iterations", "wall s", "objective", "T s", "N", "getup", "casadi", "ipopt",
                   "linear solver")


def _statuses(s: dict, stages: list) -> str:
    """Each stage's status, and where a Ctrl-C ended the run outside IPOPT (if it did)."""
    parts = [str(st.get("status", MISSING)) for st in stages]
    if s.get("interrupted"):
        parts.append(f"interrupted {s['interrupted']}")
    return " / ".join(parts) or MISSING


def _margins(s: dict) -> str:
    """The margin set a run was planned with, or 'none' (the paper's problem)."""
    margins = s.get("margins")
    return str(margins.get("name", "?")) if isinstance(margins, dict) else "none"


def summary_row(run: Run) -> str:
    """One ``<tr>`` of the summary table (the columns of :data:`SUMMARY_COLUMNS`)."""
    s = run.summary
    strat = s.get("strategy", {})
    stages = list(s.get("stages", []))
    F = ", ".join(f"{i} {CONTACT_NAMES[i]}" for i in active_contacts(run)) or MISSING
    cells = [_esc(run.path.name), _esc(s.get("task")), _esc(strat.get("forces")),
             _esc(strat.get("contacts")), _esc(strat.get("stages")), _esc(F),
             _esc(_margins(s)), _esc(_statuses(s, stages))]
    last = stages[-1] if stages else {}
    row = "".join(f"<td>{c}</td>" for c in cells) + _success_cell(s.get("success"))
    row += (f'<td class="num">{_esc(_stage_sum(stages, "iterations", s.get("iterations"), 6))}'
            f'</td><td class="num">{_esc(_stage_sum(stages, "wall_s", s.get("wall_s"), 3))}'
            f'</td><td class="num">{_esc(_fmt(last.get("objective"), 6))}</td>'
            f'<td class="num">{_esc(_fmt(s.get("T")))}</td><td class="num">{_esc(s.get("N"))}'
            "</td>")
    prov = s.get("provenance", {})
    row += "".join(f"<td>{_esc(provenance_value(run, k))}</td>"
                   for k in ("getup", "casadi", "ipopt"))
    row += f"<td>{_esc(prov.get('linear_solver', MISSING))}</td>"
    return f"<tr>{row}</tr>"


def summary_table(runs: Sequence[Run]) -> str:
    """The ``#summary-table``: one row per run."""
    head = "".join(f"<th>{_esc(c)}</th>" for c in SUMMARY_COLUMNS)
    rows = "\n".join(summary_row(r) for r in runs)
    return (f'<table id="summary-table">\n<thead><tr>{head}</tr></thead>\n'
            f"<tbody>\n{rows}\n</tbody></table>\n")


def run_metrics(run: Run) -> dict[str, str]:
    """Comparable numbers of a run, label -> formatted value (units in the labels)."""
    s, traj = run.summary, run.traj
    a0f, a0b, _ = foot_geometry(run)
    stages = list(s.get("stages", []))
    out = {
        "task": str(s.get("task")),
        "strategy": ", ".join(str(s.get("strategy", {}).get(k)) for k in
                              ("forces", "contacts", "stages")),
        "margins": _margins(s),
        "success": _fmt(bool(s.get("success"))),
        "status (last stage)": (str(stages[-1].get("status")) if stages else MISSING)
        + (f"; interrupted {s['interrupted']}" if s.get("interrupted") else ""),
        "iterations": _stage_sum(stages, "iterations", s.get("iterations"), 6),
        "wall time, s": _stage_sum(stages, "wall_s", s.get("wall_s"), 3),
        "objective (last stage)": _fmt(stages[-1].get("objective") if stages else None, 6),
        "T, s / N": f"{_fmt(s.get('T'))} / {s.get('N')}",
    }
    for j, name in enumerate(JOINT_NAMES):
        out[f"max |u{j + 1}| {name}, N m"] = _fmt(np.max(np.abs(traj["u"][:, j])))
    on = contact_on(run)
    for i in active_contacts(run):
        t_on = sum(e - b for b, e in on_intervals(on[:, i - 1], traj["t"]))
        out[f"{CONTACT_NAMES[i]}: max fn, N / time on, s"] = (
            f"{_fmt(np.max(traj['fc'][:, i - 1, 1]))} / {_fmt(t_on, 3)}")
    cop = traj["foot"][:, 2]
    out["foot: min fn0, N"] = _fmt(np.min(traj["foot"][:, 1]))
    out[f"CoP range, m (sole {-a0b:g} .. {a0f:g})"] = (
        f"{_fmt(cop.min(), 3)} .. {_fmt(cop.max(), 3)}")
    x_p = exact_cop(run)
    x_p = x_p[np.isfinite(x_p)]
    out["exact CoP x_p range, m"] = (f"{_fmt(x_p.min(), 3)} .. {_fmt(x_p.max(), 3)}"
                                     if x_p.size else MISSING)
    return out


def comparison_table(runs: Sequence[Run]) -> str:
    """The ``#comparison-table``: metrics as rows, runs side by side as columns."""
    metrics = [run_metrics(r) for r in runs]
    labels = list(dict.fromkeys(k for m in metrics for k in m))
    head = "<th>metric</th>" + "".join(f"<th>{_esc(r.path.name)}</th>" for r in runs)
    rows = "\n".join(
        f"<tr><th>{_esc(label)}</th>" + "".join(
            f'<td class="num">{_esc(m.get(label, MISSING))}</td>' for m in metrics) + "</tr>"
        for label in labels)
    return (f'<table id="comparison-table">\n<thead><tr>{head}</tr></thead>\n'
            f"<tbody>\n{rows}\n</tbody></table>\n")


def figure_images(run: Run, index: int) -> str:
    """The figures of :func:`getup.viz.plots.make_figures` as inline base64 PNG ``<img>``.

    Parameters
    ----------
    run : Run
    index : int
        The run's position in the report, part of each image's ``id``.

    Returns
    -------
    str
        HTML, one ``<img>`` a line.
    """
    parts = []
    for name, fig in make_figures(run).items():
        buf = io.BytesIO()
        try:
            fig.savefig(buf, format="png", dpi=DPI)
        finally:
            plt.close(fig)
        data = base64.b64encode(buf.getvalue()).decode("ascii")
        parts.append(f'<img class="figure" id="figure-{index}-{name}" '
                     f'alt="{_esc(run_title(run))}: {name}" src="data:image/png;base64,{data}">')
    return "\n".join(parts)


def provenance_block(run: Run) -> str:
    """A ``<details>`` with the run's provenance, strategy and weights as JSON."""
    s = run.summary
    body = {k: s.get(k) for k in ("provenance", "strategy", "weights", "contact", "stages")}
    text = json.dumps(body, indent=2, default=str)
    return (f"<details><summary>{_esc(run.path.name)}: {_esc(run_title(run))}</summary>"
            f"<pre>{_esc(text)}</pre></details>\n")


def report_html(runs: Sequence[Run]) -> str:
    """The whole report page as a string (see the module docstring)."""
    if not runs:
        raise ValueError("a report needs at least one run")
    title = ("getup report: " + run_title(runs[0]) if len(runs) == 1
             else f"getup report: {len(runs)} runs")
    date = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    parts = [f"<h1>{_esc(title)}</h1>\n",
             f"<p>Written by getup {_esc(__version__)} on {_esc(date)} from "
             + ", ".join(f"<code>{_esc(r.path)}</code>" for r in runs) + ".</p>\n",
             "<h2>Summary</h2>\n", summary_table(runs)]
    datasets = [player_data(r, name=f"{i + 1}. {r.path.name}") for i, r in enumerate(runs)]
    parts += ["<h2>Animation</h2>\n", player_html(datasets)]
    if len(runs) > 1:
        parts += ["<h2>Comparison</h2>\n", comparison_table(runs)]
    parts.append("<h2>Figures</h2>\n")
    for i, run in enumerate(runs):
        parts.append(f'<section class="run-figures" id="figures-{i}">'
                     f"<h3>{_esc(run.path.name)}: {_esc(run_title(run))}</h3>\n"
                     f"{figure_images(run, i)}\n</section>\n")
    parts.append(simulations_section(runs))
    parts += ["<h2>Provenance</h2>\n"] + [provenance_block(r) for r in runs]
    return standalone_html(title, "".join(parts), REPORT_CSS)


def write_report(runs: Sequence[Run], out_path: str | Path, *, force: bool = False) -> Path:
    """Write the self-contained HTML report of ``runs``.

    Parameters
    ----------
    runs : sequence of Run
        One or more runs read by :func:`getup.io.runs.read_run`.
    out_path : str or Path
        The ``.html`` file; its folder is created if missing.
    force : bool
        Replace an existing report getup wrote (:func:`getup.io.outputs.check_output`).

    Returns
    -------
    Path
        ``out_path``. Open it as ``file://<absolute path>`` in any browser; no server and
        no network are needed (images are data URIs, scripts inline).

    Raises
    ------
    ConfigError
        ``field="out"``: a file name not ending in .html or .htm, before anything is drawn.
    """
    out_path = Path(out_path)
    check_output(out_path, REPORT, force=force)
    text = report_html(list(runs))
    return write_file(out_path, lambda tmp: tmp.write_text(text, encoding="utf-8"))
