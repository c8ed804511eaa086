"""Seeing a run: figures, animations and the HTML report. Reads run folders only (through
:mod:`getup.io.runs`) and rebuilds the body from their ``summary.json``.

Its public names (loaded on first use, :mod:`getup._lazy`): the writers of the figures, the
animations and the report, a simulation's and a Monte Carlo's figures, and where each
writes by default (:mod:`~getup.viz.outputs`).
"""

from __future__ import annotations

from getup._lazy import lazy_names

_API = {
    "getup.viz.outputs": ("ANIMATION_FORMATS", "FPS_RANGE", "check_fps", "figures_folder",
                          "animation_file", "report_file", "simulation_folder"),
    "getup.viz.plots": ("check_image_file", "write_figures", "write_frame_strip"),
    "getup.viz.animate": ("check_format", "write_animation"),
    "getup.viz.sim_animation": ("FPS", "write_simulation_animation"),
    "getup.viz.report": ("write_report",),
    "getup.viz.simulation": ("simulation_figures", "montecarlo_figures"),
}
"""The modules of the public names, and the names each defines."""

__all__ = sorted(name for names in _API.values() for name in names)

__getattr__, __dir__ = lazy_names(__name__, _API)
