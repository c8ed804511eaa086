"""Formats: typed TOML records, the shipped data files, tasks, run folders and time grids.

The bottom layer: it imports nothing else of getup, so the physics (:mod:`getup.model`)
and the independent checker (:mod:`getup.check`) can both build on it.

Its public names (loaded on first use, :mod:`getup._lazy`): the records' error
(:class:`ConfigError`) and the shipped data files; tasks; the run folder's reader and writer;
where a command may write (the output kinds and the one destination check); the ceilings of
counts; the simulation folders' readers; margin sets.
"""

from __future__ import annotations

from getup._lazy import lazy_names

_API = {
    "getup.io.records": ("ConfigError", "data_path"),
    "getup.io.outputs": ("RUN", "SIMULATION", "MONTECARLO", "FIGURES", "IMAGE", "REPORT", "Kind",
                         "RunDestinationError", "animation", "check_output", "replaced_entries"),
    "getup.io.run_fields": ("RunFormatError",),
    "getup.io.runs": ("Run", "read_run", "write_run"),
    "getup.io.task": ("Task", "load_task", "override_keys", "task_names", "is_shipped_task",
                      "task_path", "write_poses"),
    "getup.io.limits": ("SAMPLES", "WORKERS", "REPEAT", "check_count", "check_name"),
    "getup.io.sims": ("check_label", "read_simulation", "read_montecarlo"),
    "getup.io.margins": ("Margins", "load_margins"),
}
"""The modules of the public names, and the names each defines."""

__all__ = sorted(name for names in _API.values() for name in names)

__getattr__, __dir__ = lazy_names(__name__, _API)
