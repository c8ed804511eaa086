"""The paper's figures (Figs. 5-8) from a run folder: frame strip, angles, torques, forces.

:func:`make_figures` builds the four matplotlib figures of a :class:`getup.io.runs.Run`,
:func:`write_figures` saves them as PNG and SVG. Only the run folder is read.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.backend_bases import FigureCanvasBase
from matplotlib.figure import Figure

from getup.io.grid import midpoints
from getup.io.names import JOINT_NAMES
from getup.io.outputs import (
    FIGURE_FILES,
    FIGURE_FORMATS,
    FIGURE_NAMES,
    FIGURES,
    IMAGE,
    MARK,
    check_output,
    write_file,
)
from getup.io.records import ConfigError
from getup.io.runs import Run, write_folder
from getup.viz.common import (
    CONTACT_NAMES,
    CONTACT_ON_FRACTION,
    FINAL_COLOR,
    WARM_COLOR,
    active_contacts,
    body,
    contact_law,
    contact_on,
    exact_cop,
    foot_geometry,
    foot_outline,
    on_intervals,
    run_title,
)

matplotlib.use("Agg")
import matplotlib.pyplot as plt

DPI = 120
JOINT_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b")
ON_COLOR = "#f2c14e"


def frame_indices(N: int, n_frames: int = 10) -> list[int]:
    """Every k-th node 0, k, 2k, ... plus the last one, about ``n_frames`` in all.

    ``k = ceil(N / (n_frames - 1))``; the list always starts at 0 and ends at N.

    Parameters
    ----------
    N : int
        Number of intervals (nodes 0..N).
    n_frames : int
        About how many frames.

    Returns
    -------
    list of int
    """
    k = max(1, math.ceil(N / max(1, n_frames - 1)))
    idx = list(range(0, N + 1, k))
    if idx[-1] != N:
        idx.append(N)
    return idx


def _strip_step(run: Run, shapes: list[np.ndarray], gap: float = 0.25) -> float:
    """Constant x offset (m) between consecutive frames so that none overlaps the next.

    ``shapes`` holds, for each shown frame, the points drawn there, shape (k, 2). Frame j
    spans ``[lo_j, hi_j]`` in x; the step is ``max_j (hi_j - lo_(j+1)) + gap``.
    """
    lo = np.array([s[:, 0].min() for s in shapes])
    hi = np.array([s[:, 0].max() for s in shapes])
    if len(shapes) < 2:
        return float(hi[0] - lo[0] + gap)
    return float(np.max(hi[:-1] - lo[1:]) + gap)


def draw_stick(ax: Axes, P: np.ndarray, dx: float = 0.0, *, color: str = FINAL_COLOR,
               lw: float = 2.5, alpha: float = 1.0, zorder: int = 3) -> None:
    """Draw one configuration: links O0..O5 as a polyline, joints as dots.

    Parameters
    ----------
    P : ndarray, shape (6, 2)
        O0..O5, m.
    dx : float
        Horizontal offset, m.
    """
    ax.plot(P[:, 0] + dx, P[:, 1], "-", color=color, lw=lw, alpha=alpha, zorder=zorder,
            solid_capstyle="round")
    ax.plot(P[:, 0] + dx, P[:, 1], "o", color=color, ms=lw + 1.5, alpha=alpha,
            zorder=zorder + 1, mec="black", mew=0.4)


def draw_ground_and_foot(ax: Axes, run: Run, dx: float, x_lo: float, x_hi: float) -> None:
    """Ground y = 0 from ``dx + x_lo`` to ``dx + x_hi`` (m) and the fixed foot at ``dx``.

    Parameters
    ----------
    ax : Axes
    run : Run
        Gives the foot's geometry.
    dx : float
        Horizontal offset of the frame, m.
    x_lo, x_hi : float
        Extent of the ground line relative to ``dx``, m.
    """
    ax.plot([dx + x_lo, dx + x_hi], [0.0, 0.0], color="0.35", lw=1.2, zorder=1)
    ax.fill_between([dx + x_lo, dx + x_hi], [0.0, 0.0], [-0.03, -0.03], color="0.85",
                    zorder=0, lw=0)
    outline = foot_outline(run, dx)
    ax.fill(outline[:, 0], outline[:, 1], color="0.45", alpha=0.8, zorder=2, lw=0)


def frame_strip(run: Run, n_frames: int = 10) -> Figure:
    """Paper Fig. 5 (top): every k-th frame side by side, final over warm start.

    The final solution is light blue, the warm start (``run.warm``, if any) red underneath;
    frame j is shifted by ``j * step`` in x with its own ground line and foot, and labelled
    with its time in s.

    Parameters
    ----------
    run : Run
    n_frames : int
        About how many frames (:func:`frame_indices`).

    Returns
    -------
    Figure
    """
    P, t = run.traj["P"], run.traj["t"]
    warm = None if run.warm is None else run.warm["P"]
    idx = frame_indices(run.N, n_frames)
    a0f, a0b, _ = foot_geometry(run)
    sole = np.array([[-a0b, 0.0], [a0f, 0.0]])
    shapes = [np.concatenate([P[k], sole] + ([] if warm is None else [warm[k]])) for k in idx]
    step = _strip_step(run, shapes)
    all_pts = np.concatenate(shapes)
    ymax = float(all_pts[:, 1].max()) + 0.1
    width = step * (len(idx) - 1) + float(all_pts[:, 0].max() - all_pts[:, 0].min()) + 0.4
    fig_w = float(np.clip(width * 1.6, 6.0, 22.0))
    fig_h = float(np.clip(fig_w * (ymax + 0.35) / width + 0.6, 2.2, 8.0))
    fig, ax = plt.subplots(figsize=(fig_w, fig_h), layout="constrained")
    for j, k in enumerate(idx):
        dx = j * step
        lo, hi = shapes[j][:, 0].min() - 0.08, shapes[j][:, 0].max() + 0.08
        draw_ground_and_foot(ax, run, dx, lo, hi)
        if warm is not None:
            draw_stick(ax, warm[k], dx, color=WARM_COLOR, lw=2.0, alpha=0.55, zorder=3)
        draw_stick(ax, P[k], dx, color=FINAL_COLOR, lw=2.8, zorder=5)
        ax.text(dx, -0.06, f"{t[k]:.2f} s", ha="center", va="top", fontsize=8)
    handles = [plt.Line2D([], [], color=FINAL_COLOR, lw=2.8, marker="o", label="final")]
    if warm is not None:
        handles.append(plt.Line2D([], [], color=WARM_COLOR, lw=2.0, alpha=0.55, marker="o",
                                  label="warm start"))
    ax.legend(handles=handles, loc="upper right", fontsize=8)
    ax.set_aspect("equal")
    ax.set_ylim(-0.2, ymax)
    ax.set_xlabel(f"x, m (frames shifted by {step:.2f} m each)")
    ax.set_ylabel("y, m")
    ax.set_title(f"{run_title(run)}: frames every {idx[1] - idx[0] if len(idx) > 1 else 0} "
                 f"nodes")
    return fig


def angles_figure(run: Run) -> Figure:
    """Joint angles q1..q5 vs time, deg (warm start dashed when present)."""
    t, q = run.traj["t"], run.traj["q"]
    fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
    for j in range(5):
        ax.plot(t, np.degrees(q[:, j]), color=JOINT_COLORS[j], lw=1.8,
                label=f"q{j + 1} {JOINT_NAMES[j]}")
        if run.warm is not None:
            ax.plot(run.warm["t"], np.degrees(run.warm["q"][:, j]), "--", color=JOINT_COLORS[j],
                    lw=1.0, alpha=0.6)
    if run.warm is not None:
        ax.plot([], [], "--", color="0.4", lw=1.0, label="warm start")
    q_range = _bounds_pair(run, "q_min", "q_max")
    if q_range is not None:
        _bound_lines(ax, np.degrees(q_range[0]), np.degrees(q_range[1]), "joint range")
    _finish_time_axes(ax, t, "joint angle, deg", f"{run_title(run)}: configuration angles")
    return fig


def _finish_time_axes(ax: Axes, t: np.ndarray, ylabel: str, title: str) -> None:
    """Time axis over [t0, tN] in s, the y label with its unit, title, grid and legend."""
    ax.set_xlabel("time t, s")
    ax.set_ylabel(ylabel)
    ax.set_xlim(float(t[0]), float(t[-1]))
    ax.set_title(title)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, ncols=2)


def _bound_lines(ax: Axes, lo: np.ndarray, hi: np.ndarray, label: str) -> None:
    """Dotted horizontal lines at each joint's lower and upper bound (5,), in joint colours."""
    for j in range(5):
        for value in (lo[j], hi[j]):
            ax.axhline(value, color=JOINT_COLORS[j], ls=":", lw=0.9)
    ax.plot([], [], ":", color="0.3", label=label)


def _bounds_pair(run: Run, lo_key: str, hi_key: str) -> tuple[np.ndarray, np.ndarray] | None:
    """``(lo, hi)`` of shape (5,) from ``summary["bounds"]``; ``lo`` defaults to ``-hi``.

    Each entry is a number or five numbers. None when ``hi_key`` is absent or unusable.
    """
    bounds = run.summary.get("bounds")
    if not isinstance(bounds, dict) or bounds.get(hi_key) is None:
        return None
    try:
        hi = np.broadcast_to(np.asarray(bounds[hi_key], dtype=float), (5,)).copy()
        lo = (-hi if bounds.get(lo_key) is None else
              np.broadcast_to(np.asarray(bounds[lo_key], dtype=float), (5,)).copy())
    except (TypeError, ValueError):
        return None
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        return None
    return lo, hi


def torque_bounds(run: Run) -> tuple[np.ndarray, np.ndarray] | None:
    """Torque bounds ``(u_min, u_max)``, each shape (5,) in N m, from ``summary["bounds"]``.

    ``u_max`` (a number or five numbers) is required; ``u_min`` defaults to ``-u_max``.
    Returns None when the summary has no usable bounds.
    """
    return _bounds_pair(run, "u_min", "u_max")


def torques_figure(run: Run) -> Figure:
    """Torques u1..u5 vs time, N m, piecewise constant on the intervals.

    Drawn with the bounds of :func:`torque_bounds` when present, and the band of ankle
    torques the sole can carry, ``-a0b fn0 <= u1 <= a0f fn0`` (eq. 5c, docs/conventions.md).
    """
    t, u = run.traj["t"], run.traj["u"]
    a0f, a0b, _ = foot_geometry(run)
    fn0 = run.traj["foot"][:, 1]
    fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
    ax.stairs(a0f * fn0, t, baseline=-a0b * fn0, fill=True, color=JOINT_COLORS[0], alpha=0.12,
              label="ankle range of the sole")
    for j in range(5):
        ax.stairs(u[:, j], t, color=JOINT_COLORS[j], lw=1.6, baseline=None,
                  label=f"u{j + 1} {JOINT_NAMES[j]}")
    bounds = torque_bounds(run)
    if bounds is not None:
        _bound_lines(ax, bounds[0], bounds[1], "bound")
    _finish_time_axes(ax, t, "torque, N m", f"{run_title(run)}: input torques")
    return fig


def _shade_on(ax: Axes, mask: np.ndarray, t: np.ndarray) -> None:
    for start, end in on_intervals(mask, t):
        ax.axvspan(start, end, color=ON_COLOR, alpha=0.25, lw=0, zorder=0)


def contacts_figure(run: Run) -> Figure:
    """Contact forces vs time, N: one panel per modelled contact, the foot, the CoP.

    Top: a timeline of the intervals where each contact is on (fn > 5 % of M g). Then for
    each i in F: fn_i and ft_i (signed) with the friction limits ±mu fn_i, on-intervals
    shaded. Then the foot reaction fn0, ft0 with its friction cone ±mu fn0, and the centre
    of pressure against the sole [-a0b, a0f]: the paper's u1/fn0 and the exact
    x_p = (u1 - h0 ft0) / fn0 (:func:`getup.viz.common.exact_cop`).
    """
    t, fc, foot = run.traj["t"], run.traj["fc"], run.traj["foot"]
    tm = midpoints(t)
    F = active_contacts(run)
    on = contact_on(run)
    mu = contact_law(run).mu
    a0f, a0b, _ = foot_geometry(run)
    heights = [0.45 + 0.18 * max(1, len(F))] + [1.0] * len(F) + [1.2, 0.9]
    fig, axes = plt.subplots(len(heights), 1, sharex=True, figsize=(8.0, 1.6 * sum(heights)),
                             gridspec_kw={"height_ratios": heights}, layout="constrained")
    timeline = axes[0]
    for row, i in enumerate(F):
        spans = [(s, e - s) for s, e in on_intervals(on[:, i - 1], t)]
        timeline.broken_barh(spans, (row - 0.35, 0.7), color=ON_COLOR, edgecolor="0.3", lw=0.5)
    timeline.set_yticks(range(len(F)), [f"{i} {CONTACT_NAMES[i]}" for i in F])
    timeline.set_ylim(-0.6, max(1, len(F)) - 0.4)
    timeline.set_title(f"{run_title(run)}: contact forces (shaded: fn > "
                       f"{CONTACT_ON_FRACTION:.0%} of M g = "
                       f"{CONTACT_ON_FRACTION * body(run).weight:.0f} N)")
    if not F:
        timeline.text(0.5, 0.5, "no modelled contacts", transform=timeline.transAxes,
                      ha="center", va="center")
    for ax, i in zip(axes[1:1 + len(F)], F, strict=True):
        fn, ft = fc[:, i - 1, 1], fc[:, i - 1, 0]
        _shade_on(ax, on[:, i - 1], t)
        ax.plot(tm, fn, color="#2ca02c", lw=1.6, label=f"fn{i} normal")
        ax.plot(tm, ft, color="#d62728", lw=1.3, label=f"ft{i} tangential")
        ax.plot(tm, mu * fn, ":", color="0.5", lw=0.9, label="±mu fn")
        ax.plot(tm, -mu * fn, ":", color="0.5", lw=0.9)
        ax.set_ylabel(f"{CONTACT_NAMES[i]}, N")
        ax.legend(fontsize=7, loc="upper right", ncols=3)
        ax.grid(alpha=0.3)
    ax_foot, ax_cop = axes[-2], axes[-1]
    ax_foot.fill_between(tm, -mu * foot[:, 1], mu * foot[:, 1], color="0.6", alpha=0.15, lw=0,
                         label="friction cone ±mu fn0")
    ax_foot.plot(tm, foot[:, 1], color="#2ca02c", lw=1.6, label="fn0 normal")
    ax_foot.plot(tm, foot[:, 0], color="#d62728", lw=1.3, label="ft0 tangential")
    ax_foot.set_ylabel("foot, N")
    ax_foot.legend(fontsize=7, loc="best", ncols=3)
    ax_foot.grid(alpha=0.3)
    ax_cop.axhspan(-a0b, a0f, color="0.6", alpha=0.15, lw=0, label="sole [-a0b, a0f]")
    ax_cop.axhline(-a0b, color="0.4", ls="--", lw=0.9)
    ax_cop.axhline(a0f, color="0.4", ls="--", lw=0.9)
    ax_cop.plot(tm, foot[:, 2], color="#1f77b4", lw=1.6, label="CoP u1/fn0 (paper)")
    ax_cop.plot(tm, exact_cop(run), color="#d62728", lw=1.2, ls="--",
                label="exact x_p = (u1 - h0 ft0)/fn0")
    ax_cop.set_ylabel("CoP x, m")
    ax_cop.set_xlabel("time t, s")
    ax_cop.legend(fontsize=7, loc="best", ncols=2)
    ax_cop.grid(alpha=0.3)
    axes[-1].set_xlim(float(t[0]), float(t[-1]))
    return fig


def make_figures(run: Run) -> dict[str, Figure]:
    """The four figures of a run, keyed by :data:`FIGURE_NAMES`.

    The caller owns them: close each with ``matplotlib.pyplot.close(fig)``.
    """
    builders = (frame_strip, angles_figure, torques_figure, contacts_figure)
    return {name: build(run) for name, build in zip(FIGURE_NAMES, builders, strict=True)}


def _metadata(path: Path) -> dict[str, str]:
    """The mark of getup's figures (:data:`getup.io.outputs.MARK`) in ``path``'s format."""
    return {"Software": MARK} if path.suffix.lower() == ".png" else {"Creator": MARK}


def write_figures(run: Run, out_dir: str | Path, *, force: bool = False) -> list[Path]:
    """Write the figures of a run as PNG and SVG, into a folder of their own.

    Parameters
    ----------
    run : Run
        A run folder read by :func:`getup.io.runs.read_run`.
    out_dir : str or Path
        A new or empty folder, or (with ``force``) a figures folder getup wrote, replaced
        whole (:func:`getup.io.outputs.check_output`).
    force : bool
        Replace an existing figures folder.

    Returns
    -------
    list of Path
        ``out_dir/<name>.png`` and ``.svg`` for name in :data:`FIGURE_NAMES`.

    Raises
    ------
    RunDestinationError
        ``out_dir`` may not be written.
    """
    out_dir = check_output(out_dir, FIGURES, force=force)

    def fill(tmp: Path) -> None:
        for name, fig in make_figures(run).items():
            try:
                for ext in FIGURE_FORMATS:
                    path = tmp / f"{name}.{ext}"
                    fig.savefig(path, dpi=DPI, metadata=_metadata(path))
            finally:
                plt.close(fig)

    write_folder(out_dir, fill)
    return [out_dir / name for name in FIGURE_FILES]


def check_image_file(path: str | Path, field: str = "strip") -> None:
    """Refuse an image file whose suffix matplotlib cannot write (ConfigError of ``field``).

    Parameters
    ----------
    path : str or Path
        The image file; its format follows the suffix (``.png``, ``.svg``, ``.pdf`` ...).
    field : str
        The argument that named it, for the error.
    """
    known = sorted(FigureCanvasBase.get_supported_filetypes())
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in known:
        raise ConfigError(f"{path}: an image is written in the format of its suffix, one of "
                          f".{', .'.join(known)} (not {('.' + suffix) if suffix else 'none'})",
                          field=field)


def write_frame_strip(run: Run, path: str | Path, n_frames: int = 10, *,
                      force: bool = False) -> Path:
    """Write only the frame strip (e.g. ``docs/T1_frames.png`` for the README).

    Parameters
    ----------
    run : Run
    path : str or Path
        The image file, ``.png``, ``.svg`` or ``.pdf``; its format follows the suffix.
    n_frames : int
        About how many frames (:func:`frame_indices`).
    force : bool
        Replace an existing image getup wrote (:func:`getup.io.outputs.check_output`).

    Returns
    -------
    Path

    Raises
    ------
    ConfigError
        A suffix that is not an image format (:func:`check_image_file`), before drawing.
    """
    check_image_file(path)
    path = Path(path)
    check_output(path, IMAGE, force=force)

    def draw(tmp: Path) -> None:
        fig = frame_strip(run, n_frames)
        try:
            fig.savefig(tmp, dpi=DPI, metadata=_metadata(path))
        finally:
            plt.close(fig)

    return write_file(path, draw)
