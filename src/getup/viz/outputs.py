"""Where ``getup plot``, ``getup animate`` and ``getup report`` write by default, and the
frame rates an animation may take: the same destinations for the command and the library.

Each function picks a path only; :func:`getup.io.outputs.check_output` judges it.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from getup.io.records import ConfigError
from getup.io.runs import Run

ANIMATION_FORMATS = ("gif", "mp4", "html")
"""The animation formats (:func:`getup.viz.animate.write_animation`)."""
FPS_RANGE = (1.0, 100.0)
"""Allowed frame rate of an animation, frames per second: a GIF stores frame durations in
hundredths of a second, so 100 fps is the fastest it can play; below 1 fps it is no longer
an animation."""


def check_fps(fps: float | None) -> None:
    """Refuse a frame rate outside :data:`FPS_RANGE` (None: one frame a node).

    Raises
    ------
    ConfigError
        ``field="fps"``.
    """
    lo, hi = FPS_RANGE
    if fps is not None and not lo <= fps <= hi:
        raise ConfigError(f"{fps:g} is outside the allowed range [{lo:g}, {hi:g}] frames per "
                          f"second", field="fps")


def figures_folder(run: Run, out: str | Path | None = None) -> Path:
    """The figures' folder: ``out``, default ``RUN/figures``."""
    return Path(out) if out else run.path / "figures"


def animation_file(folder: str | Path, fmt: str, out: str | Path | None = None) -> Path:
    """An animation's file: ``out``, default ``<folder>/animation.<fmt>`` (``folder``: a run
    folder, or a simulation's)."""
    return Path(out) if out else Path(folder) / f"animation.{fmt}"


def report_file(runs: Sequence[Run], out: str | Path | None = None) -> Path:
    """The report's file: ``out``, default ``RUN/report.html`` for one run and
    ``./report.html`` for several."""
    if out:
        return Path(out)
    return runs[0].path / "report.html" if len(runs) == 1 else Path("report.html")


def simulation_folder(run: Run, label: str) -> Path:
    """The folder of the simulation ``label`` of ``run`` (``RUN/sim/<label>``).

    Raises
    ------
    ConfigError
        ``field="sim"``: no simulation of that label, naming those the run has.
    """
    folder = run.path / "sim" / label
    if not (folder / "summary.json").is_file():
        known = sorted(p.name for p in (run.path / "sim").glob("*")
                       if (p / "summary.json").is_file())
        raise ConfigError(f"{label!r} is not a simulation of {run.path} (have: "
                          f"{', '.join(known) or 'none; run getup simulate first'})",
                          field="sim")
    return folder
