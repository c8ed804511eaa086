"""Shared helpers of the figures, the animation and the report (all read a run folder only).

Everything here works on a :class:`getup.io.runs.Run`: the body comes from
``summary["model"]`` (:func:`body`), the contact law from ``summary["contact"]``, the motion
from ``run.traj`` (and ``run.warm``). Arrays follow the run-folder table of
docs/conventions.md: node arrays have N+1 rows, interval (midpoint) arrays N rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from getup.io.grid import resample
from getup.io.names import CONTACT_NAMES as CONTACT_POINTS
from getup.io.records import build
from getup.io.runs import Run
from getup.model.kinematics import positions_array
from getup.model.params import ContactParams, ModelParams

CONTACT_NAMES = dict(enumerate(CONTACT_POINTS, start=1))
"""Contact point i = 1..5 (the joint position O_i) by its number."""

FINAL_COLOR = "#5aaee6"
"""Light blue of the final solution (paper Fig. 5)."""

WARM_COLOR = "#d62728"
"""Red of the warm start (paper Fig. 5)."""

CONTACT_ON_FRACTION = 0.05
"""A contact counts as *on* over an interval when its normal force exceeds this fraction
of the body weight M g (5 %, about 35 N for the nominal 71.0 kg, 696.9 N humanoid of
Table I)."""

ARROW_LENGTH_PER_WEIGHT = 0.5
"""Force arrows in the animations: a force equal to the body weight M g is 0.5 m long."""

ARROW_MIN_FRACTION = 0.01
"""Force arrows below this fraction of the body weight are not drawn."""


def body(run: Run) -> ModelParams:
    """The run's body, rebuilt from ``summary["model"]``.

    Raises
    ------
    ConfigError
        Naming the missing or bad field of summary.json.
    """
    return build(ModelParams, run.summary["model"], prefix="summary.json: model.")


def contact_law(run: Run) -> ContactParams:
    """The run's final contact law, from ``summary["contact"]`` (raises like :func:`body`)."""
    return build(ContactParams, run.summary["contact"], prefix="summary.json: contact.")


def foot_geometry(run: Run) -> tuple[float, float, float]:
    """``(a0f, a0b, h0)`` in m: toe ahead of and heel behind the ankle, ankle height."""
    m = body(run)
    return m.a0f, m.a0b, m.h0


def exact_cop(run: Run) -> np.ndarray:
    """The exact centre of pressure x_p = (u_1 - h0 ft0) / fn0 at each midpoint, m, shape
    (N,); NaN where the foot carries no load (fn0 <= 0)."""
    ft0, fn0 = run.traj["foot"][:, 0], run.traj["foot"][:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(fn0 > 0, (run.traj["u"][:, 0] - body(run).h0 * ft0) / fn0, np.nan)


def active_contacts(run: Run) -> list[int]:
    """The set F of contacts with a force, sorted, as indices 1..5 of O1..O5."""
    return sorted(int(i) for i in run.summary.get("active_contacts", []) if 1 <= int(i) <= 5)


def strategy_label(run: Run) -> str:
    """E.g. ``"A, F+C, 2S"`` from ``summary["strategy"]``."""
    strat = run.summary.get("strategy", {})
    return ", ".join(str(strat.get(k, "?")) for k in ("forces", "contacts", "stages"))


def run_title(run: Run) -> str:
    """A one-line title: task and strategy, e.g. ``"T1 (A, F+C, 2S)"``."""
    return f"{run.summary.get('task', '?')} ({strategy_label(run)})"


def contact_on(run: Run, fraction: float = CONTACT_ON_FRACTION) -> np.ndarray:
    """Which contacts are on over each interval.

    Parameters
    ----------
    run : Run
    fraction : float
        Threshold as a fraction of the body weight M g.

    Returns
    -------
    ndarray of bool, shape (N, 5)
        ``fn_i > fraction * M g`` at midpoint k, column i - 1 for contact i.
    """
    return run.traj["fc"][:, :, 1] > fraction * body(run).weight


def on_intervals(mask: np.ndarray, t: np.ndarray) -> list[tuple[float, float]]:
    """Time intervals where a per-interval flag is set.

    Parameters
    ----------
    mask : ndarray of bool, shape (N,)
        Flag of interval k, which spans ``[t[k], t[k+1]]``.
    t : ndarray, shape (N+1,)
        Node times, s.

    Returns
    -------
    list of (float, float)
        Maximal runs of set flags as ``(start, end)`` in s.
    """
    mask = np.asarray(mask, dtype=bool)
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(int), [0]))))
    return [(float(t[s]), float(t[e])) for s, e in zip(edges[::2], edges[1::2], strict=True)]


def node_average(mid: np.ndarray) -> np.ndarray:
    """Midpoint values averaged onto the nodes.

    Node k gets the mean of intervals k-1 and k; the first and last nodes take their only
    interval. Shape (N, ...) -> (N+1, ...).
    """
    mid = np.asarray(mid, dtype=float)
    nodes = np.empty((mid.shape[0] + 1, *mid.shape[1:]))
    nodes[0], nodes[-1] = mid[0], mid[-1]
    nodes[1:-1] = 0.5 * (mid[:-1] + mid[1:])
    return nodes


@dataclass(frozen=True)
class Frames:
    """What an animation shows, frame by frame.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Frame times, s.
    P : ndarray, shape (n, 6, 2)
        O0..O5 of the final solution, m.
    warm : ndarray of shape (n, 6, 2) or None
        O0..O5 of the warm start, m.
    fc : ndarray, shape (n, 5, 2)
        [ft, fn] at O1..O5, N (midpoint values averaged onto the nodes).
    foot : ndarray, shape (n, 3)
        [ft0, fn0, centre of pressure x], N, N, m; x along the sole from below the ankle.
    foot_pose : ndarray of shape (n, 3) or None
        [x m, z m, pitch rad] of the sole frame (z the height; a free foot, SPEC Simulation,
        Engines): P and the drawn foot are placed there; None: the foot at rest (welded).
    """

    t: np.ndarray
    P: np.ndarray
    warm: np.ndarray | None
    fc: np.ndarray
    foot: np.ndarray
    foot_pose: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.t.shape[0])


def frames_of(run: Run, fps: float | None = None) -> Frames:
    """The animation frames of a run.

    With ``fps`` None there is one frame per trajectory node (N+1 frames). With ``fps``
    the motion is resampled at ``n = max(2, round(T fps))`` equally spaced times on [0, T]:
    joint angles are interpolated linearly and the positions recomputed by the body's
    forward kinematics (:func:`getup.model.kinematics.positions_array`), forces
    interpolated linearly.
    Either way, shown at ``n / T`` frames per second the playback lasts T.

    Parameters
    ----------
    run : Run
    fps : float, optional
        Frames a second; None: the trajectory's nodes.

    Returns
    -------
    Frames
    """
    traj = run.traj
    fc, foot = node_average(traj["fc"]), node_average(traj["foot"])
    warm = None if run.warm is None else run.warm["P"]
    if fps is None:
        return Frames(t=traj["t"], P=traj["P"], warm=warm, fc=fc, foot=foot)
    t0, t1 = float(traj["t"][0]), float(traj["t"][-1])
    times = np.linspace(t0, t1, max(2, round((t1 - t0) * fps)))
    model = body(run)
    P = positions_array(model, resample(times, traj["t"], traj["q"]))
    if run.warm is not None:
        warm = positions_array(model, resample(times, run.warm["t"], run.warm["q"]))
    return Frames(t=times, P=P, warm=warm, fc=resample(times, traj["t"], fc),
                  foot=resample(times, traj["t"], foot))


def default_fps(run: Run, n_frames: int) -> float:
    """Frame rate that makes ``n_frames`` frames last T = ``summary["T"]`` s.

    Parameters
    ----------
    run : Run
    n_frames : int
        Number of frames.

    Returns
    -------
    float
        Frames a second; 10 when T is not positive and finite.
    """
    T = float(run.summary.get("T", run.traj["t"][-1] - run.traj["t"][0]))
    return n_frames / T if T > 0 and math.isfinite(T) else 10.0


def force_arrows(run: Run, frames: Frames) -> np.ndarray:
    """Force arrows of every frame, in m.

    Parameters
    ----------
    run : Run
        Gives the body weight and the set F.
    frames : Frames

    Returns
    -------
    ndarray, shape (n, 6, 4)
        Rows 0..4: contact i = row + 1 as ``[x, y, x + s ft, y + s fn]`` at O_i; row 5: the
        foot reaction ``[x_cop, 0, x_cop + s ft0, s fn0]``, with s = 0.5 m / (M g). Rows
        of contacts outside F and forces below 1 % of M g are NaN (not drawn).
    """
    weight = body(run).weight
    scale = ARROW_LENGTH_PER_WEIGHT / weight
    n = len(frames)
    arrows = np.full((n, 6, 4), np.nan)
    for i in active_contacts(run):
        base = frames.P[:, i]
        arrows[:, i - 1] = np.concatenate((base, base + scale * frames.fc[:, i - 1]), axis=1)
    cop = np.stack((frames.foot[:, 2], np.zeros(n)), axis=1)
    if frames.foot_pose is not None:
        cop = placed(frames.foot_pose, cop[:, None])[:, 0]
    arrows[:, 5] = np.concatenate((cop, cop + scale * frames.foot[:, :2]), axis=1)
    small = np.hypot(arrows[..., 2] - arrows[..., 0], arrows[..., 3] - arrows[..., 1])
    arrows[small < ARROW_MIN_FRACTION * ARROW_LENGTH_PER_WEIGHT] = np.nan
    return arrows


def scene_limits(run: Run, frames: Frames, arrows: np.ndarray | None = None,
                 margin: float = 0.15) -> tuple[float, float, float, float]:
    """``(xmin, xmax, ymin, ymax)`` in m enclosing every frame, the foot and the arrows
    (their finite points).

    Parameters
    ----------
    run : Run
    frames : Frames
    arrows : ndarray, shape (n, 6, 4), optional
        :func:`force_arrows`; NaN rows are ignored.
    margin : float
        Space added on every side, m.
    """
    pts = [frames.P.reshape(-1, 2), foot_polygons(run, frames).reshape(-1, 2)]
    if frames.warm is not None:
        pts.append(frames.warm.reshape(-1, 2))
    if arrows is not None:
        tips = arrows[..., 2:].reshape(-1, 2)
        pts.append(tips[np.all(np.isfinite(tips), axis=1)])
    allp = np.concatenate(pts)
    allp = allp[np.all(np.isfinite(allp), axis=1)]  # a diverged last state is not framed
    xmin, ymin = allp.min(axis=0)
    xmax, ymax = allp.max(axis=0)
    return (float(xmin - margin), float(xmax + margin), float(min(ymin, 0.0) - margin),
            float(ymax + margin))


def foot_outline(run: Run, dx: float = 0.0) -> np.ndarray:
    """The fixed foot as a closed polygon heel - toe - ankle, shape (3, 2), m.

    Parameters
    ----------
    run : Run
    dx : float
        Horizontal offset, m.
    """
    a0f, a0b, h0 = foot_geometry(run)
    return np.array([[dx - a0b, 0.0], [dx + a0f, 0.0], [dx, h0]])


def placed(foot_pose: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points of the sole frame placed at each foot pose (a rigid motion of the plane).

    Parameters
    ----------
    foot_pose : ndarray, shape (n, 3)
        [x m, z m, pitch rad] of the sole frame (z the height, pitch counter-clockwise).
    points : ndarray, shape (k, 2) or (n, k, 2)
        Points in the sole frame (the origin below the ankle on the sole, y up), m.

    Returns
    -------
    ndarray, shape (n, k, 2)
        ``(x, z) + R(pitch) p`` for each point p, m.
    """
    pose = np.asarray(foot_pose, dtype=float)
    pts = np.asarray(points, dtype=float)
    c, s = np.cos(pose[:, 2])[:, None], np.sin(pose[:, 2])[:, None]
    px, py = pts[..., 0], pts[..., 1]
    return np.stack((pose[:, 0:1] + c * px - s * py, pose[:, 1:2] + s * px + c * py), axis=-1)


def foot_polygons(run: Run, frames: Frames) -> np.ndarray:
    """The foot of every frame, heel - toe - ankle (:func:`foot_outline`), shape (n, 3, 2), m.

    At rest (``frames.foot_pose`` None) every frame holds the same outline; a free foot's
    is :func:`placed` at its pose.
    """
    outline = foot_outline(run)
    if frames.foot_pose is None:
        return np.broadcast_to(outline, (len(frames), *outline.shape)).copy()
    return placed(frames.foot_pose, outline)
