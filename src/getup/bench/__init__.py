"""``getup bench``: the paper's Table II as data, the cells, the results and the tables.

Its public names (loaded on first use, :mod:`getup._lazy`): the bench's cells from the
command's words (:func:`make_config`), :func:`run_bench` (what ``getup bench`` does with
them) and the lines it prints.
"""

from __future__ import annotations

from getup._lazy import lazy_names

_API = {
    "getup.bench.cells": ("BenchConfig", "Execution", "make_config", "run_cells"),
    "getup.bench.run": ("BenchDone", "run_bench", "start_line", "summary_line"),
}
"""The modules of the public names, and the names each defines."""

__all__ = sorted(name for names in _API.values() for name in names)

__getattr__, __dir__ = lazy_names(__name__, _API)
