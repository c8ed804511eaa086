"""The optimal control problem of one stage, transcribed to an NLP (no solver here).

:mod:`~getup.ocp.stage` builds one interval's rows once, :mod:`~getup.ocp.problem` maps it
over the grid with the decision-vector :mod:`~getup.ocp.layout`, exact derivatives come
from :mod:`~getup.ocp.assembly` and optional C code from :mod:`~getup.ocp.jit`.

Its public names (loaded on first use, :mod:`getup._lazy`): the JIT cache's folder, entries
and pruning (``getup cache``).
"""

from __future__ import annotations

from getup._lazy import lazy_names

_API = {
    "getup.ocp.jit": ("cache_dir", "cache_entries", "prune_cache"),
}
"""The modules of the public names, and the names each defines."""

__all__ = sorted(name for names in _API.values() for name in names)

__getattr__, __dir__ = lazy_names(__name__, _API)
