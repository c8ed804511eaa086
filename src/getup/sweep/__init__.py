"""``getup sweep``: many independent solves of one spec on a Dask cluster, resumable.

:mod:`~getup.sweep.spec` reads a sweep spec (docs/conventions.md, section Sweeps),
:mod:`~getup.sweep.items` expands it into items (one solve each, keyed by a hash),
:mod:`~getup.sweep.engine` runs them on a ``dask.distributed`` cluster (each item a child
process of a warm fork server on its worker, :mod:`~getup.sweep.forkserver`),
:mod:`~getup.sweep.journal` keeps every finished row, :mod:`~getup.sweep.outputs` and
:mod:`~getup.sweep.report` write ``sweep.json``, ``results.csv`` and ``report.html``.
"""
