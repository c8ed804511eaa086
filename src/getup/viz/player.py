"""A self-contained HTML/SVG player of the stick figure (no network, no libraries).

The trajectory (positions O0..O5 per frame, the warm start, the force arrows) is embedded
as JSON in a ``<script type="application/json">``; a small inline script draws it into an
inline ``<svg id="animation">``. Controls: ``#play-button``, ``#time-slider`` (frame
index 0..n-1), ``#time-label``, and ``#run-select`` when there are several runs.

The drawn frame is mirrored in attributes so that a DOM dump shows it: ``data-frame``
(index), ``data-time`` (s) and ``data-run`` on the svg, ``value`` on the slider. A URL
fragment selects what is shown on load: ``#t=0.5`` (the node nearest 0.5 s),
``#frame=3``, ``#run=1``, ``#play`` (start playing), combined with ``&``.
"""

from __future__ import annotations

import html
import json
from importlib import resources
from typing import Any

import numpy as np

from getup.io.outputs import HTML_MARK
from getup.io.runs import Run
from getup.viz.common import (
    FINAL_COLOR,
    WARM_COLOR,
    Frames,
    foot_outline,
    foot_polygons,
    force_arrows,
    frames_of,
    run_title,
    scene_limits,
)

DECIMALS = 4
"""Positions are embedded rounded to 0.1 mm."""


def _rounded(arr: np.ndarray) -> Any:
    """Nested lists rounded to :data:`DECIMALS`, NaN as None (JSON null)."""
    arr = np.round(np.asarray(arr, dtype=float), DECIMALS)
    return np.where(np.isfinite(arr), arr, None).tolist()


def player_data(run: Run, frames: Frames | None = None, name: str | None = None) -> dict:
    """The JSON-ready description of one run for the player.

    Parameters
    ----------
    run : Run
    frames : Frames, optional
        Default: one frame per node (:func:`getup.viz.common.frames_of` without fps).
    name : str, optional
        Label of the run in the selector (default: the run folder's name).

    Returns
    -------
    dict
        ``t`` (n,) s; ``P`` (n, 6, 2) m; ``warm`` (n, 6, 2) m or None; ``arrows``
        (n, 6, 4) m with None for hidden arrows; ``limits`` [xmin, xmax, ymin, ymax] m;
        ``foot`` (3, 2) m, the foot at rest; ``feet`` (n, 3, 2) m, a free foot's outline in
        each frame (``frames.foot_pose``), or None; ``T`` s; ``name``; ``title``.
    """
    frames = frames_of(run) if frames is None else frames
    arrows = force_arrows(run, frames)
    hidden = np.isnan(arrows).any(axis=2)
    arrows_list = [[None if hide else a for a, hide in zip(row, hides, strict=True)]
                   for row, hides in zip(_rounded(arrows), hidden, strict=True)]
    return {
        "name": name or run.path.name,
        "title": run_title(run),
        "T": float(frames.t[-1] - frames.t[0]),
        "t": _rounded(frames.t),
        "P": _rounded(frames.P),
        "warm": None if frames.warm is None else _rounded(frames.warm),
        "arrows": arrows_list,
        "limits": list(scene_limits(run, frames, arrows)),
        "foot": _rounded(foot_outline(run)),
        "feet": None if frames.foot_pose is None else _rounded(foot_polygons(run, frames)),
    }


PLAYER_CSS = """
.player { max-width: 960px; }
.player-controls { display: flex; gap: 0.8em; align-items: center; margin: 0.4em 0; }
.player-controls input[type=range] { flex: 1; }
#time-label { font-family: monospace; min-width: 18em; }
#animation { width: 100%; height: min(62vh, 540px); background: #fbfbfb;
             border: 1px solid #ccc; display: block; }
"""

PLAYER_JS = (resources.files("getup.viz").joinpath("player.js").read_text(encoding="utf-8")
             .replace("__WARM_COLOR__", WARM_COLOR).replace("__FINAL_COLOR__", FINAL_COLOR))
"""The player's script (``player.js``, package data), with the colours filled in."""


def player_html(datasets: list[dict],
                labels: tuple[str, str] = ("final solution", "warm start")) -> str:
    """The player as an HTML fragment (controls, svg, data and script).

    Parameters
    ----------
    datasets : list of dict
        :func:`player_data` of each run; a ``#run-select`` appears for two or more.
    labels : (str, str)
        What the body and the ghost under it are, for the legend.
    """
    data = json.dumps(datasets, separators=(",", ":")).replace("</", "<\\/")
    select = ""
    if len(datasets) > 1:
        options = "".join(f'<option value="{i}">{html.escape(d["name"])}: '
                          f'{html.escape(d["title"])}</option>'
                          for i, d in enumerate(datasets))
        select = f'<select id="run-select">{options}</select>'
    return (
        '<div class="player">\n'
        f'<div class="player-controls">{select}'
        '<button id="play-button" type="button" data-playing="false">Play</button>'
        '<input type="range" id="time-slider" min="0" max="0" step="1" value="0">'
        '<span id="time-label"></span></div>\n'
        '<svg id="animation" role="img" aria-label="stick-figure animation" '
        'data-frame="0" preserveAspectRatio="xMidYMid meet"></svg>\n'
        f'<p class="legend">light blue: {html.escape(labels[0])}; faint red: '
        f'{html.escape(labels[1])}; grey: the foot; green arrows: contact forces; black '
        'arrow: foot reaction at the centre of pressure (body weight = 0.5 m).</p>\n'
        f'<script type="application/json" id="player-data">{data}</script>\n'
        f'<script>{PLAYER_JS}</script>\n</div>\n')


def standalone_html(title: str, body: str, css: str = "") -> str:
    """A complete HTML page around ``body`` (already HTML) with the player's CSS.

    Parameters
    ----------
    title : str
        The page title (escaped here).
    body : str
        The page body, HTML.
    css : str
        Further CSS.

    Returns
    -------
    str
    """
    return (
        f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n{HTML_MARK}\n'
        f"<title>{html.escape(title)}</title>\n"
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<style>body {{ font-family: sans-serif; margin: 1.5em; }}{PLAYER_CSS}{css}</style>\n"
        f"</head>\n<body>\n{body}</body>\n</html>\n")
