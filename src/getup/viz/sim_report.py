"""The report's section on a run's simulations (``RUN/sim/*``), when it has any.

One table of the simulations (controller, engine, outcome, errors), one of the Monte
Carlos (engine, success rate and its 95 % interval), where a controller was run on both
engines their comparison (:mod:`getup.viz.engines`), and the figures a simulation folder
holds (``figures/*.png``, written by ``getup simulate --figures``) inlined as base64 PNG.
Only the simulation folders are read. :func:`simulation_players` gives the report's player
each simulation to play.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence
from pathlib import Path

from getup.io.runs import Run, RunFormatError
from getup.io.sims import read_montecarlo, read_simulation
from getup.viz.engines import engines_block
from getup.viz.player import player_data
from getup.viz.sim_animation import engine_of, simulation_frames

MISSING = "\u2014"


def _num(value: float | None, digits: int = 3) -> str:
    return MISSING if value is None else f"{value:.{digits}g}"


def _folders(run: Run) -> list[Path]:
    sim = run.path / "sim"
    return sorted(p for p in sim.iterdir() if p.is_dir()) if sim.is_dir() else []


def _images(folder: Path, engine: str) -> str:
    """The folder's figures, under a caption naming the folder and its engine."""
    pngs = sorted((folder / "figures").glob("*.png"))
    parts = [f'<p class="caption">{html.escape(folder.name)} ({html.escape(engine)}): '
             f'{", ".join(html.escape(p.stem) for p in pngs)}</p>'] if pngs else []
    for png in pngs:
        data = base64.b64encode(png.read_bytes()).decode("ascii")
        parts.append(f'<img class="figure" alt="{html.escape(folder.name)}: {png.stem}" '
                     f'src="data:image/png;base64,{data}">')
    return "\n".join(parts)


def _simulation_row(run: Run, folder: Path) -> tuple[str, str]:
    """The simulation's ``<tr>`` and its engine."""
    s, _ = read_simulation(folder)
    fall = s.get("fall")
    outcome = ("success" if s.get("success") else "failed") + (
        "" if fall is None else f": {fall['kind']} at {fall['t']:.2f} s")
    cells = [folder.name, s["controller"]["kind"], engine_of(s), outcome,
             _num(s.get("max_error")), _num(s.get("final_error")), _num(s.get("divergence_t")),
             _num(s.get("duration")), ", ".join(map(str, s.get("touches_outside_F", []))) or
             MISSING]
    return "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>", cells[2]


def _montecarlo_row(folder: Path) -> tuple[str, str]:
    """The Monte Carlo's ``<tr>`` and its engine."""
    r = read_montecarlo(folder)
    low, high = r["ci95"]
    cells = [folder.name, r["controller"]["kind"], engine_of(r), str(r["n"]),
             f"{r['kick']:g}", _num(r["success_rate"]), f"{_num(low)}-{_num(high)}",
             _num(r.get("success_rate_recoverable"))]
    return "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>", cells[2]


def simulation_players(run: Run, prefix: str) -> list[dict]:
    """The player's data of each of the run's simulations (a free foot where it is), named
    ``<prefix>/sim/<label>``; folders that do not read are left out."""
    out = []
    for folder in _folders(run):
        if not (folder / "summary.json").is_file() or (folder / "results.json").is_file():
            continue
        try:
            shown, frames = simulation_frames(folder)
        except (RunFormatError, KeyError, TypeError, ValueError):
            continue
        out.append(player_data(shown, frames, name=f"{prefix}/sim/{folder.name}"))
    return out


SIM_HEAD = ("simulation", "controller", "engine", "outcome", "max error, rad",
            "final error, rad", "divergence, s", "duration, s", "touches outside F")
MC_HEAD = ("Monte Carlo", "controller", "engine", "samples", "kick, rad/s", "success rate",
           "95 % CI", "among recoverable kicks")


def simulations_section(runs: Sequence[Run]) -> str:
    """The ``<h2>Simulations</h2>`` section, or '' when no run has a simulation folder."""
    parts = []
    for i, run in enumerate(runs):
        sims, mcs, images = [], [], []
        for folder in _folders(run):
            try:
                if (folder / "results.json").is_file():
                    row, engine = _montecarlo_row(folder)
                    mcs.append(row)
                elif (folder / "summary.json").is_file():
                    row, engine = _simulation_row(run, folder)
                    sims.append(row)
                else:
                    continue
            except (RunFormatError, KeyError, TypeError, ValueError):
                continue  # a folder of another format or a half-written one: not shown
            images.append(_images(folder, engine))
        if not (sims or mcs):
            continue
        body = f'<section class="run-sims" id="sims-{i}"><h3>{html.escape(run.path.name)}</h3>\n'
        for head, rows, table_id in ((SIM_HEAD, sims, "sim"), (MC_HEAD, mcs, "mc")):
            if rows:
                cols = "".join(f"<th>{html.escape(c)}</th>" for c in head)
                body += (f'<table id="{table_id}-table-{i}"><thead><tr>{cols}</tr></thead>'
                         f"<tbody>{''.join(rows)}</tbody></table>\n")
        body += engines_block(_folders(run), i)
        parts.append(body + "\n".join(x for x in images if x) + "</section>\n")
    return ("<h2>Simulations</h2>\n" + "".join(parts)) if parts else ""
