"""The limits of what a user gives, in one place (README: what bad input gets): the ceilings
of counts, and the names that become folder names (:func:`check_name`).

A count above its ceiling is refused before any work starts (and before memory grows with
it), with a :class:`~getup.io.records.ConfigError` naming the field; the command line
names the flag. The grid N of a task has its range in the task's record
(:class:`getup.io.task.Task`, 4 to 2000).
"""

from __future__ import annotations

import numbers

from getup.io.records import ConfigError

SAMPLES = 10_000
"""Monte-Carlo samples of one ``getup simulate`` (and of a sweep's ``[simulate]``): about
1 s of one core each for a 5 s plan, so 10,000 take about 1.5 h on two cores."""
ITEMS = 5_000
"""Items of one sweep (grid points x ``[monte_carlo]`` samples) or cells of one bench
(tasks x strategies x repeats): each is a solve of seconds to minutes."""
REPEAT = 100
"""``getup bench --repeat``."""
WORKERS = 64
"""Processes started here at once: ``simulate --jobs``, ``bench --jobs``, ``sweep
--workers`` (each holds a compiled plant or a solver, 150-300 MiB)."""


def check_count(value: object, field: str, ceiling: int, least: int = 1) -> int:
    """Refuse a count that is not an integer in [least, ceiling].

    Parameters
    ----------
    value : object
        The count given.
    field : str
        Its name, for the message (``samples``, ``jobs`` ...).
    ceiling : int
        The largest allowed (one of this module's constants).
    least : int
        The smallest allowed.

    Returns
    -------
    int

    Raises
    ------
    ConfigError
        ``field=field``.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ConfigError(f"{value!r} is not an integer", field=field)
    if not least <= value <= ceiling:
        raise ConfigError(f"{value} is outside the allowed range [{least}, {ceiling:,}]",
                          field=field)
    return int(value)


def check_name(name: object, field: str) -> str:
    """Refuse a name read from a file where it becomes a folder name.

    Parameters
    ----------
    name : object
        The name (a task's or a sweep spec's ``name``).
    field : str
        Where it came from, for the message (``mine.toml: name``).

    Returns
    -------
    str
        ``name``: one non-empty path component of letters, digits and ``._+-``, not starting
        with a dot.

    Raises
    ------
    ConfigError
        ``field`` names the file's field.
    """
    ok = isinstance(name, str) and 0 < len(name) <= 100 and not name.startswith(".") and all(
        c.isalnum() or c in "._+-" for c in name) and name.isascii()
    if not ok:
        raise ConfigError(f"{name!r} cannot name a folder: give 1 to 100 letters, digits and "
                          f"._+- (not starting with a dot)", field=field)
    return name
