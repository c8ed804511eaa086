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
from typing import Any

import numpy as np

from getup.io.runs import Run
from getup.viz.common import (
    FINAL_COLOR,
    WARM_COLOR,
    Frames,
    foot_outline,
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
        Default: one frame per node (:func:`getup.viz_common.frames_of` without fps).
    name : str, optional
        Label of the run in the selector (default: the run folder's name).

    Returns
    -------
    dict
        ``t`` (n,) s; ``P`` (n, 6, 2) m; ``warm`` (n, 6, 2) m or None; ``arrows``
        (n, 6, 4) m with None for hidden arrows; ``limits`` [xmin, xmax, ymin, ymax] m;
        ``foot`` (3, 2) m; ``T`` s; ``name``; ``title``.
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
    }


PLAYER_CSS = """
.player { max-width: 960px; }
.player-controls { display: flex; gap: 0.8em; align-items: center; margin: 0.4em 0; }
.player-controls input[type=range] { flex: 1; }
#time-label { font-family: monospace; min-width: 18em; }
#animation { width: 100%; height: min(62vh, 540px); background: #fbfbfb;
             border: 1px solid #ccc; display: block; }
"""

PLAYER_JS = """
(function () {
  "use strict";
  var NS = "http://www.w3.org/2000/svg";
  var runs = JSON.parse(document.getElementById("player-data").textContent);
  var svg = document.getElementById("animation");
  var slider = document.getElementById("time-slider");
  var button = document.getElementById("play-button");
  var label = document.getElementById("time-label");
  var select = document.getElementById("run-select");
  var TICK_MS = 15;
  var run = null, scene = null, frame = 0, playing = false, wall0 = 0, t0 = 0;

  function el(name, attrs, parent) {
    var e = document.createElementNS(NS, name);
    for (var k in attrs) { e.setAttribute(k, attrs[k]); }
    if (parent) { parent.appendChild(e); }
    return e;
  }
  function pts(P) { return P.map(function (p) { return p[0] + "," + p[1]; }).join(" "); }

  function build(r) {
    run = runs[r];
    while (svg.firstChild) { svg.removeChild(svg.firstChild); }
    var L = run.limits, w = L[1] - L[0], h = L[3] - L[2];
    svg.setAttribute("viewBox", L[0] + " " + (-L[3]) + " " + w + " " + h);
    svg.setAttribute("data-run", r);
    var g = el("g", {transform: "scale(1,-1)"}, svg);
    el("rect", {x: L[0] - 20, y: L[2] - 20, width: w + 40, height: 20 - L[2],
      fill: "#e6e6e6"}, g);
    el("line", {x1: L[0] - 20, y1: 0, x2: L[1] + 20, y2: 0, stroke: "#555",
      "stroke-width": 0.008}, g);
    el("polygon", {points: pts(run.foot), fill: "#777"}, g);
    scene = {arrows: []};
    if (run.warm) {
      scene.warm = el("polyline", {fill: "none", stroke: "WARM", "stroke-width": 0.025,
        "stroke-opacity": 0.4, "stroke-linejoin": "round", "stroke-linecap": "round",
        "class": "warm"}, g);
    }
    scene.body = el("polyline", {fill: "none", stroke: "FINAL", "stroke-width": 0.04,
      "stroke-linejoin": "round", "stroke-linecap": "round", "class": "final"}, g);
    scene.joints = [];
    for (var j = 0; j < 6; j++) {
      scene.joints.push(el("circle", {r: 0.022, fill: "FINAL", stroke: "#000",
        "stroke-width": 0.005}, g));
    }
    for (var a = 0; a < 6; a++) {
      var ag = el("g", {"class": a < 5 ? "contact-arrow" : "foot-arrow"}, g);
      var color = a < 5 ? "#2a9d3a" : "#333";
      scene.arrows.push({g: ag, line: el("line", {stroke: color, "stroke-width": 0.012}, ag),
                         head: el("polygon", {fill: color}, ag)});
    }
    slider.max = run.t.length - 1;
    slider.setAttribute("max", run.t.length - 1);
    if (select) { select.value = String(r); }
  }

  function drawArrow(s, a) {
    if (!a) { s.g.setAttribute("display", "none"); return; }
    s.g.setAttribute("display", "inline");
    var dx = a[2] - a[0], dy = a[3] - a[1], len = Math.hypot(dx, dy);
    var hl = Math.min(0.06, 0.4 * len), hw = 0.6 * hl, ux = dx / len, uy = dy / len;
    var bx = a[2] - ux * hl, by = a[3] - uy * hl;
    s.line.setAttribute("x1", a[0]); s.line.setAttribute("y1", a[1]);
    s.line.setAttribute("x2", bx); s.line.setAttribute("y2", by);
    s.head.setAttribute("points", a[2] + "," + a[3] + " " + (bx - uy * hw) + "," +
      (by + ux * hw) + " " + (bx + uy * hw) + "," + (by - ux * hw));
  }

  function draw(k) {
    k = Math.max(0, Math.min(run.t.length - 1, Math.round(k)));
    frame = k;
    var P = run.P[k];
    scene.body.setAttribute("points", pts(P));
    if (scene.warm) { scene.warm.setAttribute("points", pts(run.warm[k])); }
    for (var j = 0; j < 6; j++) {
      scene.joints[j].setAttribute("cx", P[j][0]);
      scene.joints[j].setAttribute("cy", P[j][1]);
    }
    for (var a = 0; a < 6; a++) { drawArrow(scene.arrows[a], run.arrows[k][a]); }
    svg.setAttribute("data-frame", k);
    svg.setAttribute("data-time", run.t[k].toFixed(3));
    slider.value = k;
    slider.setAttribute("value", k);
    label.textContent = "t = " + run.t[k].toFixed(2) + " s / " + run.T.toFixed(2) +
      " s (node " + k + " of " + (run.t.length - 1) + ")";
  }

  function setPlaying(on) {
    playing = on;
    button.textContent = on ? "Pause" : "Play";
    button.setAttribute("data-playing", on ? "true" : "false");
    if (on) {
      if (frame >= run.t.length - 1) { draw(0); }
      wall0 = performance.now();
      t0 = run.t[frame];
      setTimeout(step, TICK_MS);
    }
  }

  function step() {
    if (!playing) { return; }
    var target = t0 + (performance.now() - wall0) / 1000, k = frame;
    while (k + 1 < run.t.length && run.t[k + 1] <= target) { k++; }
    draw(k);
    if (k >= run.t.length - 1) { setPlaying(false); } else { setTimeout(step, TICK_MS); }
  }

  function nearest(time) {
    var best = 0;
    for (var k = 1; k < run.t.length; k++) {
      if (Math.abs(run.t[k] - time) < Math.abs(run.t[best] - time)) { best = k; }
    }
    return best;
  }

  function fromHash() {
    var opts = {};
    location.hash.replace(/^#/, "").split("&").forEach(function (kv) {
      if (kv) { var p = kv.split("="); opts[decodeURIComponent(p[0])] = p.length > 1 ?
        decodeURIComponent(p[1]) : ""; }
    });
    var r = parseInt(opts.run, 10);
    build(r >= 0 && r < runs.length ? r : 0);
    var k = 0;
    if (opts.frame !== undefined && isFinite(parseInt(opts.frame, 10))) {
      k = parseInt(opts.frame, 10);
    } else if (opts.t !== undefined && isFinite(parseFloat(opts.t))) {
      k = nearest(parseFloat(opts.t));
    }
    setPlaying(false);
    draw(k);
    if (opts.play !== undefined) { setPlaying(true); }
  }

  slider.addEventListener("input", function () { setPlaying(false); draw(+slider.value); });
  button.addEventListener("click", function () { setPlaying(!playing); });
  if (select) {
    select.addEventListener("change", function () {
      setPlaying(false); build(+select.value); draw(0);
    });
  }
  window.addEventListener("hashchange", fromHash);
  fromHash();
})();
""".replace("WARM", WARM_COLOR).replace("FINAL", FINAL_COLOR)


def player_html(datasets: list[dict]) -> str:
    """The player as an HTML fragment (controls, svg, data and script).

    Parameters
    ----------
    datasets : list of dict
        :func:`player_data` of each run; a ``#run-select`` appears for two or more.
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
        '<p class="legend">light blue: final solution; faint red: warm start; green '
        'arrows: contact forces; black arrow: foot reaction at the centre of pressure '
        '(body weight = 0.5 m).</p>\n'
        f'<script type="application/json" id="player-data">{data}</script>\n'
        f'<script>{PLAYER_JS}</script>\n</div>\n')


def standalone_html(title: str, body: str, css: str = "") -> str:
    """A complete HTML page around ``body`` (already HTML) with the player's CSS."""
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{html.escape(title)}</title>\n"
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<style>body {{ font-family: sans-serif; margin: 1.5em; }}{PLAYER_CSS}{css}</style>\n"
        f"</head>\n<body>\n{body}</body>\n</html>\n")
