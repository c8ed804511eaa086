"""The ``getup`` command line.

Each group of sub-commands lives in its own module exposing ``register(subparsers)``; the
registered handler is a function ``(args) -> int`` (the exit code). Usage errors and bad
data exit 2 with a one-line message and no traceback, as argparse does.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from getup import numerics
from getup._version import __version__
from getup.cli.errors import OneLineParser, UsageError, usage_text
from getup.io import ConfigError

COMMAND_MODULES = ("getup.cli.solve", "getup.cli.simulate", "getup.cli.viz", "getup.cli.bench",
                   "getup.cli.cache", "getup.cli.sweep", "getup.cli.export")
"""Modules that add sub-commands; every one must be importable (a missing one is a broken
installation, reported as such, never a silently shorter command list)."""



def refusal(exc: ValueError) -> str | None:
    """The one line of a library refusal that a command let through: a run folder a reader
    refuses (:class:`~getup.io.runs.RunFormatError`) or a destination that may not be
    written (:class:`~getup.io.outputs.RunDestinationError`); None for any other error (a
    bug, shown with its traceback)."""
    from getup.io import RunDestinationError, RunFormatError

    if isinstance(exc, RunDestinationError):
        return exc.say("--force")
    if isinstance(exc, RunFormatError):
        return str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    return None


def build_parser() -> argparse.ArgumentParser:
    """The top-level parser with the sub-commands of every module in :data:`COMMAND_MODULES`.

    Raises
    ------
    ImportError
        A module of :data:`COMMAND_MODULES` is missing (a packaging bug).
    """
    parser = OneLineParser(
        prog="getup",
        description="Plan whole-body motions of a planar humanoid with unscheduled contacts.")
    parser.add_argument("--version", action="version", version=f"getup {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name in COMMAND_MODULES:
        try:
            module = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name == name:
                raise ImportError(f"getup: sub-command module {name} is missing: the "
                                  f"installation is broken (reinstall getup)") from exc
            raise
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``getup`` console script; returns the exit code.

    Called as a program (``argv`` None), it first re-executes itself under the pinned
    numerics (:mod:`getup.numerics`) unless it already runs under them.
    """
    if argv is None:
        numerics.exec_pinned(["-m", "getup", *sys.argv[1:]])
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args))
    except UsageError as exc:
        parser.exit(2, f"getup: error: {exc}\n")
    except ConfigError as exc:
        parser.exit(2, f"getup: error: {usage_text(exc)}\n")
    except ValueError as exc:
        message = refusal(exc)
        if message is None:
            raise
        parser.exit(2, f"getup: error: {message}\n")
    except KeyboardInterrupt:
        print("getup: interrupted", file=sys.stderr)
        return 130
    return 0
