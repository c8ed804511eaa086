"""The engine: items on a ``dask.distributed`` cluster, each finished row handed back at once.

:class:`Engine` starts an embedded ``LocalCluster`` (processes, one single-threaded worker
a core) or connects to a running scheduler (``dask scheduler`` + ``dask worker``). Only
plain data travels: the item records go out, the rows come back; every worker builds its
own problems (CasADi graphs do not pickle and JIT libraries are machine-local). Workers
must see the sweep folder at the same path (checked before the first item). A worker
that dies under an item gets the item rescheduled by Dask, up to
``distributed.scheduler.allowed-failures`` times, after which the item is a
``killed worker`` row. Dask keeps no state across clients: resuming is the journal's job.
"""

from __future__ import annotations

import contextlib
import logging
import os
import re
import secrets
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from getup import procs
from getup.io.records import ConfigError
from getup.sweep.worker import run_item

CONNECT_TIMEOUT_S = 5.0
"""How long to wait for a scheduler given by address, s."""


@dataclass(frozen=True)
class EngineOptions:
    """How items run.

    Attributes
    ----------
    scheduler : str or None
        ``tcp://HOST:PORT`` of a running scheduler; None starts a LocalCluster.
    workers : int or None
        LocalCluster workers (default: the number of CPUs); ignored with ``scheduler``.
    timeout : float
        Wall-time limit of one item, s.
    isolation : {'fork', 'spawn'}
    check, item_reports : bool
    """

    scheduler: str | None = None
    workers: int | None = None
    timeout: float = 900.0
    isolation: str = "fork"
    check: bool = True
    item_reports: bool = False

    def __post_init__(self) -> None:
        if self.scheduler is not None and not ADDRESS.fullmatch(self.scheduler):
            raise ConfigError(f"{self.scheduler!r} is not a scheduler address "
                              f"[tcp://]HOST:PORT (e.g. tcp://10.0.0.5:8786)",
                              field="scheduler")


ADDRESS = re.compile(r"((tcp|tls|ucx)://)?(\[[0-9a-fA-F:.]+\]|[^\s/:\[\]]+):[0-9]{1,5}")
"""A Dask scheduler address as ``--scheduler`` takes it."""


def _probe(path: str, token: str) -> bool:
    """On a worker: whether it sees the sweep folder (its token file) at ``path``."""
    try:
        return Path(path).read_text() == token
    except OSError:
        return False


def _has_bokeh() -> bool:
    """Whether the Dask dashboard can run (it needs bokeh, not a dependency of getup)."""
    import importlib.util

    return importlib.util.find_spec("bokeh") is not None


def _dashboard(client: Any) -> str | None:
    """The dashboard's address when it runs, else None."""
    return client.dashboard_link if _has_bokeh() else None


class Engine:
    """A connection to a Dask cluster, embedded or remote; a context manager.

    Raises
    ------
    ConfigError
        ``field="scheduler"``: the scheduler cannot be reached; ``field="workers"``: fewer
        than one worker, or a LocalCluster that did not start.
    """

    def __init__(self, options: EngineOptions) -> None:
        self.options = options
        self.cluster = None
        self.client = None
        self.start_s = 0.0
        self._after_interrupt = contextlib.ExitStack()  # SIGINT ignored until __exit__

    def __enter__(self) -> Engine:
        try:
            return self._start()
        except BaseException:  # close what did start (a cluster without its client ...)
            self.__exit__(None, None, None)
            raise

    def _start(self) -> Engine:
        from distributed import Client, LocalCluster

        t0 = time.perf_counter()
        opts = self.options
        if opts.scheduler is None:
            n = opts.workers or os.cpu_count() or 1
            if n < 1:
                raise ConfigError(f"must be at least 1, got {n}", field="workers")
            try:
                with procs.sigint_ignored():  # the workers inherit it: a Ctrl-C is the client's
                    self.cluster = LocalCluster(n_workers=n, threads_per_worker=1,
                                                processes=True, dashboard_address=":0",
                                                silence_logs=logging.ERROR)
            except (RuntimeError, OSError) as exc:  # a worker that cannot import getup ...
                raise ConfigError(f"the embedded LocalCluster of {n} workers did not start "
                                  f"({exc}); is getup importable in a fresh python?",
                                  field="workers") from None
            self.client = Client(self.cluster)
        else:
            try:
                self.client = Client(opts.scheduler, timeout=CONNECT_TIMEOUT_S)
            except (OSError, TimeoutError, ValueError) as exc:
                raise ConfigError(f"cannot reach the Dask scheduler {opts.scheduler} "
                                  f"({type(exc).__name__}: {str(exc).splitlines()[0][:120]})",
                                  field="scheduler") from None
        self.start_s = time.perf_counter() - t0
        return self

    def __exit__(self, *exc: Any) -> None:
        try:
            if self.client is not None:
                self.client.close()
            if self.cluster is not None:
                self.cluster.close()
        finally:
            self._after_interrupt.close()  # SIGINT as it was before a Ctrl-C (see run)

    @property
    def address(self) -> str:
        """The scheduler's address (``tcp://HOST:PORT``)."""
        return self.client.scheduler.address

    def threads(self) -> int:
        """Worker threads in the cluster now (items that can run at once)."""
        return sum(self.client.nthreads().values())

    def info(self) -> dict[str, Any]:
        """``sweep.json``'s ``engine``: kind, scheduler address, workers (threads)."""
        return {"kind": "dask", "scheduler": self.address, "workers": self.threads(),
                "embedded": self.cluster is not None, "dashboard": _dashboard(self.client),
                "isolation": self.options.isolation, "start_s": self.start_s}

    def check_folder(self, out: Path) -> None:
        """Refuse a cluster whose workers do not see ``out`` at the same path.

        Raises
        ------
        ConfigError
            ``field="scheduler"``, naming the workers that do not.
        """
        if self.cluster is not None:
            return
        token = secrets.token_hex(8)
        probe = out / ".sweep-probe"
        probe.write_text(token)
        try:
            seen = self.client.run(_probe, str(out.resolve() / ".sweep-probe"), token)
        finally:
            probe.unlink(missing_ok=True)
        blind = sorted(w for w, ok in seen.items() if not ok)
        if not seen or blind:
            raise ConfigError(f"the workers {', '.join(blind) or '(none)'} do not see the sweep "
                              f"folder {out.resolve()} (it must be on a file system they share, "
                              f"at the same path)", field="scheduler")

    def running(self) -> int:
        """Items being processed on the workers now (at most the thread count)."""
        try:
            busy = sum(len(v) for v in self.client.processing().values())
        except (OSError, TimeoutError):
            return 0
        return min(busy, self.threads())

    def run(self, items: Sequence[dict[str, Any]], out: Path,
            on_row: Callable[[dict[str, Any]], None],
            on_tick: Callable[[], None] | None = None) -> bool:
        """Run the items; ``on_row(row)`` in this thread as each one finishes.

        Parameters
        ----------
        items : sequence of dict
            Item records (:meth:`getup.sweep.items.Item.record`).
        out : Path
            The sweep folder.
        on_row : callable
            ``on_row(row)`` with each finished item's row.
        on_tick : callable, optional
            ``on_tick()`` about once a second.

        Returns
        -------
        bool
            True if interrupted (Ctrl-C): finished rows were handed over, the rest cancelled.
        """
        from distributed import wait
        from distributed.client import FutureCancelledError
        from distributed.scheduler import KilledWorker

        opts = self.options
        futures = {}
        for item in items:
            fut = self.client.submit(run_item, item, str(out.resolve()), opts.timeout,
                                     opts.isolation, opts.check, opts.item_reports,
                                     key=f"getup-item-{item['key']}", pure=False)
            futures[fut] = item
        pending = set(futures)
        try:
            while pending:
                try:
                    done, pending = wait(pending, timeout=1.0, return_when="FIRST_COMPLETED")
                except TimeoutError:
                    done = set()
                for fut in done:
                    on_row(self._row(fut, futures[fut], KilledWorker, FutureCancelledError))
                if on_tick is not None:
                    on_tick()
        except KeyboardInterrupt:
            # A second Ctrl-C (or the group-wide copy `timeout -s INT` sends) must not cut
            # the hand-over short: SIGINT is ignored until the engine has shut down.
            self._after_interrupt.enter_context(procs.sigint_ignored())
            for fut in [f for f in pending if f.done()]:
                on_row(self._row(fut, futures[fut], KilledWorker, FutureCancelledError))
            self.client.cancel(list(pending))
            return True
        return False

    @staticmethod
    def _row(fut: Any, item: dict[str, Any], killed: type, cancelled: type) -> dict[str, Any]:
        """The row of a finished future; a worker that died is a row with that status."""
        try:
            return fut.result()
        except killed as exc:
            status, detail = "killed worker", str(exc)
        except cancelled:
            status, detail = "cancelled", ""
        except Exception as exc:
            status, detail = f"error ({type(exc).__name__})", str(exc)
        return {"key": item["key"], "status": status, "success": False, "check": "none",
                "iterations": None, "wall_s": None, "objective": None, "run": item["run"],
                "poses_recomputed": False, "detail": detail[:500], "log": item["run"] + ".log"}
