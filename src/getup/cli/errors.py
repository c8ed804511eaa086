"""The command line's errors: bad input is one line on stderr and exit code 2.

The library names the argument at fault (:class:`getup.io.records.ConfigError` ``field``);
:func:`usage_text` says it in the command line's words, naming the flag that set it.
"""

from __future__ import annotations

import argparse
from typing import NoReturn

from getup.io import ConfigError


class UsageError(Exception):
    """Bad command-line input: printed as ``getup: error: ...`` and exit code 2."""


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose own errors (an unknown flag, a value of the wrong type, a
    missing argument) are one line, as every other bad input is: no usage block above it
    (``--help`` shows it). Its sub-command parsers are of the same class."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


FLAGS = {"forces": "--forces", "contacts": "--contacts", "stages": "--stages",
         "overrides": "--set", "model": "--model", "tasks": "--tasks",
         "strategies": "--strategies", "jobs": "--jobs", "repeat": "--repeat",
         "timeout": "--timeout", "margins": "--margins", "scheduler": "--scheduler",
         "workers": "--workers", "out": "--out", "spec": "SPEC",
         "warm_start": "--warm-start", "neighbour": "--warm-start", "label": "--label",
         "dt": "--dt", "controller": "--controller", "contact": "--contact",
         "samples": "--samples", "seed": "--seed", "kick": "--kick", "format": "--format",
         "fps": "--fps", "strip": "--strip", "sim": "--sim", "engine": "--engine",
         "geometry": "--geometry", "noise": "--noise", "delay": "--delay",
         "estimator": "--estimator"}
"""The flag of each library argument the command line passes on; other fields (a task's
``task``, a file's field path) are named as the library names them."""


def usage_text(exc: ConfigError, given: dict[str, str] | None = None) -> str:
    """The one-line message of a library error, in the command line's words.

    Parameters
    ----------
    exc : ConfigError
        Its ``field`` is replaced by the flag of :data:`FLAGS`; a key the command line set
        is named by its flag: ``given[key]`` (``--N`` for a key N that ``--N`` set), else
        ``--set KEY``.
    given : dict of str to str, optional
        The flag that set each override key, for the keys set by a flag of their own.
    """
    given = given or {}
    flag = FLAGS.get(exc.field, exc.field)
    if exc.field == "overrides" and exc.key is not None:
        twice = exc.message == "given twice"  # by --set and by its own flag, say
        text = f"{f'{flag} {exc.key}' if twice else given.get(exc.key, f'{flag} {exc.key}')}: "
        text += exc.message
        if twice and exc.key in ("N", "T"):
            text += " (--N and --T count as --set N and --set T)"
        return text
    if exc.direct and exc.overrides:  # a key the command line set: named by its flag
        key = exc.overrides[0]
        _, sep, rest = exc.message.partition(f"{key}: ")
        return f"{given.get(key, f'--set {key}')}: {rest if sep else exc.message}"
    text = f"{flag}: {exc.message}" if flag else exc.message
    if exc.overrides:
        return text + f" (with --set {', '.join(exc.overrides)} from the command line)"
    return text
