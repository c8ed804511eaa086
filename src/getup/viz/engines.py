"""The report's comparison of the two engines for a run (``RUN/sim/*`` of both engines).

For each controller that a run has simulated (or Monte-Carlo'd) with more than one engine
(``plant.engine``: getup's welded-foot plant, MuJoCo's free foot), :func:`engines_block`
gives a table of the folders side by side (engine, success, fall, max and final error, the
foot's slip and pitch, the peak foot force ``fn0``), a film strip (the simulated bodies at
the same times, one row a simulation, each foot drawn where it is, the plan as a ghost) and
the error, foot-force and pitch traces on shared axes. Only the simulation folders and their
run are read.
"""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path

import matplotlib
import numpy as np

from getup.io.runs import RunFormatError
from getup.io.sims import read_montecarlo, read_simulation
from getup.viz.common import FINAL_COLOR, WARM_COLOR, foot_polygons
from getup.viz.sim_animation import engine_of, simulation_frames

matplotlib.use("Agg")
import matplotlib.pyplot as plt

MISSING = "\u2014"
SNAPSHOTS = 6
"""Times of the film strip, equally spaced over the longest simulation."""
HEAD = ("folder", "engine", "controller", "success", "fall", "max error, rad",
        "final error, rad", "slip, mm", "max |pitch|, rad", "peak fn0, N")


def _num(value: float | None, digits: int = 3) -> str:
    return MISSING if value is None or not np.isfinite(value) else f"{value:.{digits}g}"


def simulation_metrics(folder: Path) -> dict[str, str]:
    """One simulation's row of the comparison (:data:`HEAD` -> text).

    The slip is the sole's largest distance along x from where it was at t = 0, the pitch
    the largest |pitch| (a free foot's ``foot_pose``; a welded foot: 0); the peak fn0 the
    largest normal force on the sole over the steps.
    """
    s, a = read_simulation(folder)
    fall = s.get("fall")
    pose = a.get("foot_pose")
    welded = " (welded)" if pose is None else ""
    slip = 0.0 if pose is None else float(np.nanmax(np.abs(pose[:, 0] - pose[0, 0])))
    pitch = 0.0 if pose is None else float(np.nanmax(np.abs(pose[:, 2])))
    return dict(zip(HEAD, (
        folder.name, engine_of(s), s["controller"]["kind"],
        "yes" if s.get("success") else "no",
        "none" if fall is None else f"{fall['kind']} at {fall['t']:.2f} s",
        _num(s.get("max_error")), _num(s.get("final_error")), _num(1e3 * slip) + welded,
        _num(pitch) + welded, _num(float(np.nanmax(a["foot"][:, 1])), 4)), strict=True))


def montecarlo_metrics(folder: Path) -> dict[str, str]:
    """A Monte Carlo's row: its success rate, its falls by kind, the median of the
    samples' max and final errors (the foot's motion is not kept per sample)."""
    r = read_montecarlo(folder)
    rows = r["samples"]
    falls = ", ".join(f"{k} {v}" for k, v in sorted((r.get("falls") or {}).items()))

    def median(key: str) -> str:
        v = [x[key] for x in rows if x.get(key) is not None]
        return MISSING if not v else "median " + _num(float(np.median(v)))

    ok = sum(bool(x["success"]) for x in rows)
    return dict(zip(HEAD, (
        folder.name, engine_of(r), r["controller"]["kind"],
        f"{ok}/{len(rows)} samples", falls or "none", median("max_error"),
        median("final_error"), MISSING, MISSING, MISSING), strict=True))


def _groups(folders: list[Path]) -> dict[str, list[tuple[Path, str, str]]]:
    """Controller kind -> [(folder, 'sim' or 'mc', engine)] of the readable folders, the
    simulations first, each kind by engine."""
    groups: dict[str, list[tuple[Path, str, str]]] = {}
    for folder in folders:
        try:
            if (folder / "results.json").is_file():
                doc, kind = read_montecarlo(folder), "mc"
            elif (folder / "summary.json").is_file():
                doc, kind = read_simulation(folder)[0], "sim"
            else:
                continue
            controller = str(doc["controller"]["kind"])
        except (RunFormatError, KeyError, TypeError, ValueError):
            continue
        groups.setdefault(controller, []).append((folder, kind, engine_of(doc)))
    return {c: sorted(v, key=lambda x: (x[1] != "sim", x[2], x[0].name))
            for c, v in groups.items()}


def _png(fig) -> str:
    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", dpi=80)
    finally:
        plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def film_strip(folders: list[tuple[Path, str]], n: int = SNAPSHOTS):
    """The simulated bodies at the same n times, one row a (folder, engine) (a figure).

    Each row draws its foot (heel - toe - ankle) where the simulation has it, the body
    and the plan's pose as a ghost; a simulation that stopped (a fall) is shown at its last
    frame.
    """
    shown = [simulation_frames(f) for f, _ in folders]
    T = max(float(fr.t[-1]) for _, fr in shown)
    times = np.linspace(0.0, T, n)
    pts = np.concatenate([np.concatenate((fr.P.reshape(-1, 2), fr.warm.reshape(-1, 2),
                                          foot_polygons(run, fr).reshape(-1, 2)))
                          for run, fr in shown])
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    (x0, y0), (x1, y1) = pts.min(axis=0) - 0.1, pts.max(axis=0) + 0.1
    y0 = min(y0, -0.05)
    fig, axes = plt.subplots(len(shown), n, figsize=(2.0 * n, 1.9 * len(shown) + 0.4),
                             squeeze=False)
    for row, ((run, fr), (folder, engine)) in enumerate(zip(shown, folders, strict=True)):
        feet = foot_polygons(run, fr)
        for col, t in enumerate(times):
            ax = axes[row, col]
            k = int(np.argmin(np.abs(fr.t - min(t, fr.t[-1]))))
            ax.axhspan(y0 - 1, 0, color="0.9", zorder=0)
            ax.axhline(0, color="0.35", lw=0.8)
            ax.plot(fr.warm[k, :, 0], fr.warm[k, :, 1], "-", color=WARM_COLOR, lw=2,
                    alpha=0.35)
            ax.fill(feet[k, :, 0], feet[k, :, 1], color="0.4", lw=0)
            ax.plot(fr.P[k, :, 0], fr.P[k, :, 1], "-o", color=FINAL_COLOR, lw=2, ms=3,
                    mec="black", mew=0.4)
            ax.set_xlim(x0, x1)
            ax.set_ylim(y0, y1)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            ended = " (end)" if t > fr.t[-1] + 1e-9 else ""
            ax.set_title(f"t = {fr.t[k]:.2f} s{ended}", fontsize=8)
        axes[row, 0].set_ylabel(f"{folder.name}\n{engine}", fontsize=8)
    fig.tight_layout()
    return fig


def traces(folders: list[tuple[Path, str]]):
    """The worst joint error, the sole's normal force and the foot's pitch over time, one
    line a (folder, engine) (a figure)."""
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.2))
    for folder, engine in folders:
        _, a = read_simulation(folder)
        label = f"{folder.name} ({engine})"
        axes[0].plot(a["t"], np.max(np.abs(a["q"] - a["q_ref"]), axis=1), lw=1, label=label)
        axes[1].plot(a["t"][:-1], a["foot"][:, 1], lw=1, label=label)
        pose = a.get("foot_pose")
        axes[2].plot(a["t"], np.zeros_like(a["t"]) if pose is None else pose[:, 2], lw=1,
                     label=label)
    axes[0].set_yscale("log")
    axes[0].set_ylim(bottom=1e-4)
    for ax, name in zip(axes, ("max_j |q - q_ref| (rad)", "fn0 (N)", "foot pitch (rad)"),
                        strict=True):
        ax.set_xlabel("t (s)")
        ax.set_ylabel(name)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def engines_block(folders: list[Path], index: int) -> str:
    """The comparison of a run's engines (HTML), '' when no controller has two engines.

    Parameters
    ----------
    folders : list of Path
        The run's ``sim/*`` folders.
    index : int
        The run's position in the report (part of the element ids
        ``engines-table-<index>-<controller>``, ``engines-strip-<index>-<controller>`` and
        ``engines-traces-<index>-<controller>``).
    """
    parts = []
    for controller, items in _groups(folders).items():
        if len({engine for _, _, engine in items}) < 2:
            continue
        rows = [simulation_metrics(f) if kind == "sim" else montecarlo_metrics(f)
                for f, kind, _ in items]
        head = "".join(f"<th>{html.escape(c)}</th>" for c in HEAD)
        body = "".join("<tr>" + "".join(f"<td>{html.escape(r[c])}</td>" for c in HEAD)
                       + "</tr>" for r in rows)
        key = html.escape(f"{index}-{controller}")
        parts.append(f"<h4>Engines compared: {html.escape(controller)}</h4>\n"
                     f'<table id="engines-table-{key}"><thead><tr>{head}</tr></thead>'
                     f"<tbody>{body}</tbody></table>\n")
        sims = [(f, engine) for f, kind, engine in items if kind == "sim"]
        if sims:
            for name, fig in (("strip", film_strip(sims)), ("traces", traces(sims))):
                parts.append(f'<img class="figure" id="engines-{name}-{key}" '
                             f'alt="{html.escape(controller)}: engines, {name}" '
                             f'src="data:image/png;base64,{_png(fig)}">\n')
    return "".join(parts)
