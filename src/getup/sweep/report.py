"""``DIR/report.html``: one self-contained page about a sweep (no network, no script).

Success rate (solved and passing ``getup check``) per value of every varied parameter
(continuous Monte-Carlo values in quartile bins, list values by their sum), a heatmap for
each pair of axes with few values, histograms of iterations and wall seconds (inline PNG),
the status counts, and the worst items with links to their own ``report.html``
(:func:`getup.viz.report.write_report`) and logs.
"""

from __future__ import annotations

import base64
import html
import io
import itertools
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from getup.sweep.journal import ok

MAX_LEVELS = 12
"""A parameter with more distinct values than this is shown in quartile bins."""


def _esc(value: Any) -> str:
    return html.escape(str(value))


def _level(value: Any) -> Any:
    """A parameter value as a groupable level: a list by its sum."""
    if isinstance(value, list | tuple):
        return round(float(sum(value)), 6)
    return value


def levels(records: Sequence[dict], column: str) -> list[tuple[str, list[dict]]]:
    """The records grouped by their value of ``column`` (bins when there are many).

    Parameters
    ----------
    records : sequence of dict
        Results records (:func:`getup.sweep.outputs.result_rows`); those without ``column``
        are left out.
    column : str
        A parameter column.

    Returns
    -------
    list of (str, list of dict)
        Label of each value or bin, and its records.
    """
    values = [(_level(r.get(column)), r) for r in records if column in r]
    distinct = sorted({v for v, _ in values}, key=lambda v: (str(type(v)), v))
    numeric = all(isinstance(v, int | float) and not isinstance(v, bool) for v in distinct)
    if len(distinct) <= MAX_LEVELS or not numeric:
        return [(str(v), [r for w, r in values if w == v]) for v in distinct]
    qs = sorted(v for v, _ in values)
    edges = [qs[min(len(qs) - 1, math.floor(q * len(qs)))] for q in (0, 0.25, 0.5, 0.75)]
    edges.append(qs[-1])
    groups = []
    for lo, hi in itertools.pairwise(edges):
        last = hi == edges[-1]
        members = [r for v, r in values if lo <= v < hi or (last and v == hi)]
        groups.append((f"{lo:.4g} - {hi:.4g}", members))
    return groups


def _rate(rows: Sequence[dict]) -> float:
    return sum(ok(r) for r in rows) / len(rows) if rows else float("nan")


def _colour(rate: float) -> str:
    """Red (0) through yellow to green (1)."""
    if math.isnan(rate):
        return "#eee"
    r, g = (255, int(510 * rate)) if rate < 0.5 else (int(510 * (1 - rate)), 200)
    return f"rgb({r},{g},80)"


def rate_table(records: Sequence[dict], column: str) -> str:
    """Success rate per value of one parameter.

    Parameters
    ----------
    records : sequence of dict
        Results records.
    column : str
        The parameter column.

    Returns
    -------
    str
        An HTML table.
    """
    lines = [f"<h3>{_esc(column)}</h3><table><tr><th>value</th><th>items</th><th>ok</th>"
             f"<th>rate</th></tr>"]
    for label, rows in levels(records, column):
        rate = _rate(rows)
        lines.append(f"<tr><td>{_esc(label)}</td><td>{len(rows)}</td>"
                     f"<td>{sum(ok(r) for r in rows)}</td><td style='background:"
                     f"{_colour(rate)}'>{rate:.0%}</td></tr>")
    return "".join(lines) + "</table>"


def heatmap(records: Sequence[dict], a: str, b: str) -> str:
    """Success rate over two parameters, one cell a pair of values.

    Parameters
    ----------
    records : sequence of dict
        Results records.
    a, b : str
        The parameter columns of the rows and of the columns.

    Returns
    -------
    str
        An HTML table.
    """
    la, lb = levels(records, a), levels(records, b)
    keys_b = [label for label, _ in lb]
    out = [f"<h3>{_esc(a)} x {_esc(b)}</h3><table><tr><th>{_esc(a)} \\ {_esc(b)}</th>"]
    out += [f"<th>{_esc(k)}</th>" for k in keys_b]
    out.append("</tr>")
    for label, rows_a in la:
        ids = {id(r) for r in rows_a}
        out.append(f"<tr><th>{_esc(label)}</th>")
        for _, rows_b in lb:
            both = [r for r in rows_b if id(r) in ids]
            rate = _rate(both)
            text = f"{rate:.0%} ({len(both)})" if both else ""
            out.append(f"<td style='background:{_colour(rate)}'>{text}</td>")
        out.append("</tr>")
    return "".join(out) + "</table>"


def histograms(records: Sequence[dict]) -> str:
    """Iterations and wall seconds of the solved items, as one inline PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    its = [r["iterations"] for r in records if r.get("iterations") is not None]
    secs = [r["wall_s"] for r in records if r.get("wall_s") is not None]
    if not its:
        return "<p>No item has iterations to show.</p>"
    fig, axes = plt.subplots(1, 2, figsize=(9, 3), dpi=90)
    axes[0].hist(its, bins=min(30, max(5, len(its) // 3)), color="#4a7ab5")
    axes[0].set_xlabel("IPOPT iterations (all stages)")
    axes[1].hist(secs, bins=min(30, max(5, len(secs) // 3)), color="#b5854a")
    axes[1].set_xlabel("wall time of the solve, s")
    for ax in axes:
        ax.set_ylabel("items")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    plt.close(fig)
    data = base64.b64encode(buf.getvalue()).decode()
    return f"<img alt='iterations and seconds' src='data:image/png;base64,{data}'>"


def worst(records: Sequence[dict], k: int) -> list[dict]:
    """The ``k`` worst items: not ok first, then the slowest.

    Parameters
    ----------
    records : sequence of dict
        Results records.
    k : int
        How many.
    """
    return sorted(records, key=lambda r: (ok(r), -(r.get("wall_s") or 0.0)))[:k]


def write_item_reports(out: Path, records: Sequence[dict]) -> dict[str, str]:
    """Write ``report.html`` of each record's run folder that can be read; key -> path.

    Parameters
    ----------
    out : Path
        The sweep folder.
    records : sequence of dict
        Results records; ``run`` is relative to ``out``. An existing report is kept.

    Returns
    -------
    dict of str to str
        Item key -> the report's path relative to ``out``.
    """
    from getup.io.runs import RunFormatError, read_run
    from getup.viz.report import write_report

    links = {}
    for r in records:
        folder = out / r["run"]
        try:
            run = read_run(folder)
        except RunFormatError:
            continue
        if not (folder / "report.html").exists():
            write_report([run], folder / "report.html")
        links[r["key"]] = f"{r['run']}/report.html"
    return links


def report_html(title: str, record: dict, records: Sequence[dict], params: Sequence[str],
                worst_rows: Sequence[dict], links: dict[str, str]) -> str:
    """The page (see the module docstring).

    Parameters
    ----------
    title : str
    record : dict
        The ``sweep.json`` record (``n``, ``wall_s``, ``engine``, ``statuses``).
    records : sequence of dict
        Results records of the finished items.
    params : sequence of str
        The parameter columns.
    worst_rows : sequence of dict
        The records of the worst-items table.
    links : dict of str to str
        Item key -> report path, relative to the sweep folder.

    Returns
    -------
    str
        The HTML text.
    """
    n_ok = sum(ok(r) for r in records)
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{_esc(title)}</title>"
             "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;"
             "margin-bottom:1em}td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}"
             "</style></head><body>",
             f"<h1>{_esc(title)}</h1>",
             f"<p>{len(records)} of {record['n']} items finished; <b>{n_ok} solved and passed "
             f"getup check ({n_ok / max(len(records), 1):.1%})</b>; wall {record['wall_s']:.1f} s"
             f" on {_esc(record['engine'].get('workers'))} workers "
             f"({_esc(record['engine'].get('scheduler'))}).</p>",
             "<h2>Status</h2><table><tr><th>status</th><th>items</th></tr>"]
    parts += [f"<tr><td>{_esc(s)}</td><td>{c}</td></tr>" for s, c in
              sorted(record.get("statuses", {}).items(), key=lambda x: -x[1])]
    parts.append("</table><h2>Success rate per parameter</h2>")
    varied = [p for p in params if p != "sample" and len(levels(records, p)) > 1]
    parts += [rate_table(records, p) for p in varied] or ["<p>No parameter varies.</p>"]
    few = [p for p in varied if len(levels(records, p)) <= MAX_LEVELS]
    if len(few) >= 2:
        parts.append("<h2>Heatmaps</h2>")
        parts += [heatmap(records, a, b) for a, b in itertools.combinations(few, 2)]
    parts += ["<h2>Iterations and time</h2>", histograms(records), "<h2>Worst items</h2>",
              "<table><tr><th>key</th><th>status</th><th>check</th><th>iterations</th>"
              "<th>wall s</th><th>parameters</th><th>report</th><th>log</th></tr>"]
    for r in worst_rows:
        link = (f"<a href='{_esc(links[r['key']])}'>report</a>" if r["key"] in links else "")
        shown = "; ".join(f"{p} = {r.get(p)}" for p in params if p in r)
        wall = f"{r['wall_s']:.2f}" if r.get("wall_s") is not None else ""
        parts.append(f"<tr><td>{_esc(r['key'])}</td><td>{_esc(r['status'])}</td>"
                     f"<td>{_esc(r['check'])}</td><td>{_esc(r.get('iterations') or '')}</td>"
                     f"<td>{wall}</td><td style='text-align:left'>{_esc(shown)}</td>"
                     f"<td>{link}</td><td><a href='{_esc(r.get('log', ''))}'>log</a></td></tr>")
    parts.append("</table></body></html>")
    return "".join(parts)


def write_sweep_report(out: Path, title: str, record: dict, records: Sequence[dict],
                       params: Sequence[str], k: int = 5) -> Path:
    """Write ``out/report.html`` and the reports of the ``k`` worst items.

    Parameters
    ----------
    out : Path
        The sweep folder.
    title : str
    record : dict
        The ``sweep.json`` record.
    records : sequence of dict
        Results records of the finished items.
    params : sequence of str
        The parameter columns.
    k : int
        How many worst items get a report.

    Returns
    -------
    Path
        ``out/report.html``.
    """
    bad = worst(records, k)
    links = write_item_reports(out, bad)
    path = out / "report.html"
    path.write_text(report_html(title, record, records, params, bad, links))
    return path
