"""The animation of a simulation: the simulated body over its plan, drawn as a ghost.

:func:`simulation_frames` turns a simulation folder (``RUN/sim/<label>``) into the frames
of :mod:`getup.viz.animate`: the simulated body (the plant's own body, all five contact
points with their forces), the plan's pose at the same time as the ghost under it, the foot
reaction at the exact centre of pressure x_p. Only the simulation folder and its run folder
are read.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from getup.io.grid import midpoints, resample
from getup.io.names import NLINK
from getup.io.outputs import animation, check_output
from getup.io.records import build
from getup.io.runs import Run, read_run
from getup.io.sims import read_simulation
from getup.model.kinematics import positions_array
from getup.model.params import ModelParams
from getup.viz.animate import check_format, write_animation
from getup.viz.common import Frames, body, node_average

FPS = 25.0
"""Frames a second of a simulation's animation (its 5 ms steps are too many to draw)."""


def simulation_frames(folder: str | Path, fps: float = FPS) -> tuple[Run, Frames]:
    """The frames of a simulation, and its run dressed to draw them.

    Parameters
    ----------
    folder : str or Path
        ``RUN/sim/<label>``.
    fps : float
        Frames a second of simulated time.
    force : bool
        Replace an existing animation getup wrote (checked before the frames are made).

    Returns
    -------
    run : Run
        The planned run, its summary showing all five contact points (the plant's) and a
        title naming the controller; ``T`` the simulated duration, s.
    frames : Frames
        t (n,) s; P (n, 6, 2) the simulated body, m; warm (n, 6, 2) the plan at the same
        times (held at the goal after T), m; fc (n, 5, 2) N; foot (n, 3) [ft0, fn0, x_p].

    Raises
    ------
    RunFormatError
        A missing or unreadable simulation or run folder.
    """
    summary, a = read_simulation(folder)
    run = read_run(summary["run"])
    plant = build(ModelParams, summary["plant"]["model"], prefix="summary.json: plant.model.")
    t = a["t"]
    times = np.linspace(float(t[0]), float(t[-1]), max(2, round((t[-1] - t[0]) * fps)))
    steps = midpoints(t)
    frames = Frames(t=times, P=positions_array(plant, resample(times, t, a["q"])),
                    warm=positions_array(body(run), resample(times, t, a["q_ref"])),
                    fc=resample(times, t, node_average(a["fc"])),
                    foot=resample(times, steps, a["foot"]))
    kind = summary["controller"]["kind"]
    fall = summary.get("fall")
    ending = "" if fall is None else f", falls ({fall['kind']}) at {fall['t']:.2f} s"
    shown = {**run.summary, "active_contacts": list(range(1, NLINK + 1)), "T": float(t[-1]),
             "task": f"{run.summary.get('task', '?')}: {kind} simulation{ending}"}
    return dataclasses.replace(run, summary=shown), frames


def write_simulation_animation(folder: str | Path, out_path: str | Path | None = None,
                               fmt: str = "gif", fps: float = FPS, *,
                               force: bool = False) -> Path:
    """Write the animation of a simulation (default ``RUN/sim/<label>/animation.<fmt>``).

    ``fmt`` is 'gif', 'mp4' or 'html' (see :func:`getup.viz.animate.write_animation`); the
    animation plays in simulated time.

    Parameters
    ----------
    folder : str or Path
        The simulation folder ``RUN/sim/<label>``.
    out_path : str or Path, optional
        The file to write; None: ``animation.<fmt>`` in ``folder``.
    fmt : {'gif', 'mp4', 'html'}
        The format.
    fps : float
        Frames a second of simulated time.
    force : bool
        Replace an existing animation getup wrote (checked before the frames are made).

    Returns
    -------
    Path
        The file written.
    """
    out = Path(folder) / f"animation.{fmt}" if out_path is None else Path(out_path)
    check_format(out, fmt)
    check_output(out, animation(fmt), force=force)
    run, frames = simulation_frames(folder, fps)
    return write_animation(run, out, fmt, fps, frames=frames, labels=("simulated", "plan"),
                           force=force)
