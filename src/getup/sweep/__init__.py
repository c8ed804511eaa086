"""``getup sweep``: many independent solves of one spec on a Dask cluster, resumable.

:mod:`~getup.sweep.spec` reads a sweep spec (docs/conventions.md, section Sweeps),
:mod:`~getup.sweep.items` expands it into items (one solve each, keyed by a hash),
:mod:`~getup.sweep.engine` runs them on a ``dask.distributed`` cluster (each item a child
process of a warm fork server on its worker, :mod:`~getup.sweep.forkserver`),
:mod:`~getup.sweep.journal` keeps every finished row, :mod:`~getup.sweep.outputs` and
:mod:`~getup.sweep.report` write ``sweep.json``, ``results.csv`` and ``report.html``.

Its public names (loaded on first use, :mod:`getup._lazy`): :func:`setup_sweep` (what
``getup sweep`` does), the spec's reader and the shipped specs, the items, the engine's
options, a row's verdict (:func:`ok`).
"""

from __future__ import annotations

from getup._lazy import lazy_names

_API = {
    "getup.sweep.setup": ("SweepSetup", "SweepDone", "setup_sweep"),
    "getup.sweep.spec": ("SweepSpec", "load_spec", "sweep_names"),
    "getup.sweep.sampling": ("DISTRIBUTIONS",),
    "getup.sweep.items": ("Item", "expand"),
    "getup.sweep.engine": ("EngineOptions",),
    "getup.sweep.run": ("run_items",),
    "getup.sweep.journal": ("ok",),
}
"""The modules of the public names, and the names each defines."""

__all__ = sorted(name for names in _API.values() for name in names)

__getattr__, __dir__ = lazy_names(__name__, _API)
