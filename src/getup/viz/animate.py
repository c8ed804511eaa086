"""The motion of a run in real time: GIF (Pillow), MP4 (ffmpeg from imageio-ffmpeg) or HTML.

Frames and timing
-----------------
With ``fps=None`` there is exactly one frame per trajectory node, N+1 frames, shown at
``(N+1) / T`` frames per second so that the playback lasts T = ``summary["T"]`` s (each
node is on screen for T/(N+1) s, a hair shorter than the node spacing T/N). With an
explicit ``fps`` the motion is resampled at ``max(2, round(T fps))`` equally spaced times
(:func:`getup.viz.common.frames_of`), which again lasts about T.

A GIF stores frame durations in hundredths of a second: the durations are rounded so that
the cumulative time of each frame is right to 10 ms (the total is T to 10 ms).

Each frame shows the final solution (light blue) over the warm start (faint red) when
there is one, the foot (at rest, or where a free foot is: ``Frames.foot_pose``), the contact
forces of the modelled contacts as arrows at O_i, the foot reaction at the centre of
pressure (a body weight is 0.5 m long) and a time stamp.
"""

from __future__ import annotations

from io import BytesIO
from pathlib import Path

import imageio_ffmpeg
import matplotlib
import numpy as np
from matplotlib.animation import AbstractMovieWriter, FFMpegWriter
from matplotlib.patches import FancyArrowPatch
from PIL import Image

from getup.io.outputs import MARK, animation, check_output, write_file
from getup.io.records import ConfigError
from getup.io.runs import Run
from getup.viz.common import (
    FINAL_COLOR,
    WARM_COLOR,
    Frames,
    default_fps,
    foot_polygons,
    force_arrows,
    frames_of,
    run_title,
    scene_limits,
)
from getup.viz.outputs import ANIMATION_FORMATS as FORMATS
from getup.viz.player import player_data, player_html, standalone_html

matplotlib.use("Agg")
import matplotlib.pyplot as plt

SUFFIXES = {"gif": (".gif",), "mp4": (".mp4",), "html": (".html", ".htm")}
"""The file names each format is written to (Pillow and ffmpeg pick the container by it)."""


def check_format(out_path: str | Path, fmt: str) -> None:
    """Refuse an unknown format, or an output file whose suffix is not the format's.

    Raises
    ------
    ConfigError
        ``field="format"`` or ``field="out"``, before any frame is drawn.
    """
    if fmt not in FORMATS:
        raise ConfigError(f"{fmt!r} is not one of {', '.join(FORMATS)}", field="format")
    suffix = Path(out_path).suffix.lower()
    if suffix not in SUFFIXES[fmt]:
        other = next((f for f, s in SUFFIXES.items() if suffix in s), None)
        hint = f" ({suffix} is the {other} format's)" if other else ""
        given = repr(suffix) if suffix else "none"
        raise ConfigError(f"{out_path}: a {fmt} animation is written to a file ending in "
                          f"{' or '.join(SUFFIXES[fmt])}, not {given}{hint}", field="out")


FIGSIZE = (8.0, 4.5)
"""Animation size, in; at the default 100 dpi 800 x 450 pixels."""
AXES_RECT = (0.08, 0.11, 0.9, 0.8)
"""Axes position in figure fractions (left, bottom, width, height)."""


def _fit_box(xmin: float, xmax: float, ymin: float,
             ymax: float) -> tuple[float, float, float, float]:
    """Widen the x or raise the y limits (m) so that 1 m is as long along x and y."""
    box = (AXES_RECT[2] * FIGSIZE[0]) / (AXES_RECT[3] * FIGSIZE[1])
    w, h = xmax - xmin, ymax - ymin
    if w / h < box:
        pad = 0.5 * (box * h - w)
        return xmin - pad, xmax + pad, ymin, ymax
    return xmin, xmax, ymin, ymin + w / box


class TimedPillowWriter(AbstractMovieWriter):
    """A GIF writer (Pillow) whose frame durations add up to the real playback time.

    GIF durations are whole hundredths of a second; frame k gets
    ``round(100 (k+1) / fps) - round(100 k / fps)`` of them instead of a constant
    ``int(1000 / fps)`` ms, so the error does not accumulate. Built on matplotlib's public
    :class:`AbstractMovieWriter` interface (setup, grab_frame, finish).
    """

    def setup(self, fig, outfile, dpi=None) -> None:
        """Start a GIF of ``fig`` at ``outfile``.

        Parameters
        ----------
        fig : matplotlib.figure.Figure
        outfile : str or Path
            The GIF file.
        dpi : float, optional
            Resolution; None: the figure's.
        """
        super().setup(fig, outfile, dpi=dpi)
        self.images: list[Image.Image] = []

    def grab_frame(self, **savefig_kwargs) -> None:
        """Render the figure once as an RGBA frame."""
        buf = BytesIO()
        self.fig.savefig(buf, **{**savefig_kwargs, "format": "rgba", "dpi": self.dpi})
        width, height = self.frame_size
        self.images.append(Image.frombuffer("RGBA", (width, height), buf.getbuffer(), "raw",
                                            "RGBA", 0, 1))

    def finish(self) -> None:
        """Write the GIF with per-frame durations (ms, multiples of 10)."""
        n = len(self.images)
        cs = np.round(100.0 * np.arange(n + 1) / self.fps)
        durations = [int(10 * max(1.0, d)) for d in np.diff(cs)]
        self.images[0].save(self.outfile, save_all=True, append_images=self.images[1:],
                            duration=durations, loop=0, comment=MARK.encode())


class _Scene:
    """The artists of one animation frame and how to move them to frame k."""

    def __init__(self, run: Run, frames: Frames,
                 labels: tuple[str, str] = ("final", "warm start")) -> None:
        self.frames = frames
        self.arrows = force_arrows(run, frames)
        self.fig = plt.figure(figsize=FIGSIZE)
        ax = self.fig.add_axes(AXES_RECT)
        xmin, xmax, ymin, ymax = _fit_box(*scene_limits(run, frames, self.arrows))
        ax.set_xlim(xmin, xmax)
        ax.set_ylim(ymin, ymax)
        ax.set_aspect("equal")
        ax.axhline(0.0, color="0.35", lw=1.2, zorder=1)
        ax.axhspan(-10.0, 0.0, color="0.9", zorder=0)
        self.feet = foot_polygons(run, frames)
        (self.foot,) = ax.fill(self.feet[0, :, 0], self.feet[0, :, 1], color="0.45", zorder=2,
                               lw=0)
        ax.set_xlabel("x, m")
        ax.set_ylabel("y, m")
        ax.set_title(run_title(run), fontsize=10)
        self.warm = None
        if frames.warm is not None:
            (self.warm,) = ax.plot([], [], "-o", color=WARM_COLOR, lw=2.5, ms=4, alpha=0.35,
                                   zorder=3, label=labels[1])
        (self.body,) = ax.plot([], [], "-o", color=FINAL_COLOR, lw=3.5, ms=6, mec="black",
                               mew=0.5, zorder=5, solid_capstyle="round", label=labels[0])
        self.patches = []
        for a in range(6):
            patch = FancyArrowPatch((0, 0), (0, 0), arrowstyle="-|>", mutation_scale=12,
                                    lw=1.6, color="#2a9d3a" if a < 5 else "#333333",
                                    zorder=6)
            ax.add_patch(patch)
            self.patches.append(patch)
        ax.legend(loc="upper right", fontsize=8)
        self.stamp = ax.text(0.02, 0.95, "", transform=ax.transAxes, ha="left", va="top",
                             family="monospace", fontsize=9)

    def update(self, k: int) -> None:
        """Move every artist to frame ``k``."""
        P = self.frames.P[k]
        self.body.set_data(P[:, 0], P[:, 1])
        if self.frames.foot_pose is not None:
            self.foot.set_xy(self.feet[k])
        if self.warm is not None:
            self.warm.set_data(self.frames.warm[k][:, 0], self.frames.warm[k][:, 1])
        for patch, arrow in zip(self.patches, self.arrows[k], strict=True):
            visible = bool(np.all(np.isfinite(arrow)))
            patch.set_visible(visible)
            if visible:
                patch.set_positions((arrow[0], arrow[1]), (arrow[2], arrow[3]))
        n = len(self.frames)
        self.stamp.set_text(f"t = {self.frames.t[k]:5.2f} s  (frame {k + 1}/{n})")


def _movie_writer(fmt: str, fps: float) -> TimedPillowWriter | FFMpegWriter:
    if fmt == "gif":
        return TimedPillowWriter(fps=fps)
    matplotlib.rcParams["animation.ffmpeg_path"] = imageio_ffmpeg.get_ffmpeg_exe()
    return FFMpegWriter(fps=fps, codec="h264", metadata={"comment": MARK},
                        extra_args=["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                                    "-pix_fmt", "yuv420p"])


def write_animation(run: Run, out_path: str | Path, fmt: str = "gif",
                    fps: float | None = None, dpi: int = 100, *, frames: Frames | None = None,
                    labels: tuple[str, str] = ("final", "warm start"),
                    force: bool = False) -> Path:
    """Write the motion of a run as an animation.

    Parameters
    ----------
    run : Run
        A run folder read by :func:`getup.io.runs.read_run`.
    out_path : str or Path
        The file to write; its folder is created if missing.
    fmt : {"gif", "mp4", "html"}
        GIF via Pillow (TimedPillowWriter), MP4 (H.264) via FFMpegWriter with the ffmpeg
        binary of imageio-ffmpeg, or a self-contained HTML page with an SVG player.
    fps : float, optional
        Frame rate. None: N+1 frames, one per node, at (N+1)/T frames per second, so the
        playback lasts T (see the module docstring).
    dpi : int
        Resolution of GIF and MP4 frames (the figure is 8 x 4.5 in).
    frames : Frames, optional
        What to show instead of the run's own frames (a simulation's, with the plan as the
        ghost: :func:`getup.viz.sim_animation.simulation_frames`); shown at ``fps``, default
        as many a second as make them last their time span.
    labels : (str, str)
        Legend of the body and of the ghost drawn under it.
    force : bool
        Replace an existing animation getup wrote (:func:`getup.io.outputs.check_output`:
        its suffix is ``.<fmt>``; checked before any frame is drawn).

    Returns
    -------
    Path
        ``out_path``.

    Raises
    ------
    ConfigError
        Unknown ``fmt``, an ``out_path`` not ending in the format's suffix
        (:func:`check_format`), or an ``fps`` that is not a positive finite number; before
        any frame is drawn.
    RunDestinationError
        ``out_path`` may not be written.
    """
    check_format(out_path, fmt)
    if fps is not None and (isinstance(fps, bool) or not isinstance(fps, int | float)
                            or not 0 < fps < float("inf")):
        raise ConfigError(f"{fps!r} must be a positive number of frames a second", field="fps")
    out_path = Path(out_path)
    check_output(out_path, animation(fmt), force=force)
    frames = frames_of(run, fps) if frames is None else frames
    if fmt == "html":
        body = f"<h1>{run_title(run)}</h1>\n" + player_html([player_data(run, frames)],
                                                             labels)
        text = standalone_html(run_title(run), body)
        return write_file(out_path, lambda tmp: tmp.write_text(text, encoding="utf-8"))
    play_fps = default_fps(run, len(frames)) if fps is None else float(fps)

    def movie(tmp: Path) -> None:
        scene = _Scene(run, frames, labels)
        try:
            writer = _movie_writer(fmt, play_fps)
            with writer.saving(scene.fig, str(tmp), dpi):
                for k in range(len(frames)):
                    scene.update(k)
                    writer.grab_frame()
        finally:
            plt.close(scene.fig)

    return write_file(out_path, movie)
