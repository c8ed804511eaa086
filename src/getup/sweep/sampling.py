"""Values of a sweep axis: grid values and scales, and the Monte-Carlo distributions.

A Monte-Carlo entry is a one-key table naming its distribution (:data:`DISTRIBUTIONS`);
a grid entry is a list of values or ``{ scale = [...] }``. A relative entry (``rel``,
``scale``) multiplies the item's own value of that key (its task's, body's or contact
law's, after the base and grid values), every entry of a list-valued key alike for
``scale``, each entry by its own factor for ``rel``.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from getup.io.records import ConfigError

DISTRIBUTIONS = {
    "rel": "rel = r (each entry times a uniform factor in [1 - r, 1 + r], 0 < r < 1)",
    "uniform": "uniform = [lo, hi] (integers when both are integers)",
    "loguniform": "loguniform = [lo, hi] (0 < lo <= hi; rounded for an integer key)",
    "choice": "choice = [v, ...] (one of the values, equally likely)",
    "scale": "scale = [f, ...] (the value times one of the factors, equally likely)",
}
"""The distributions a ``[monte_carlo]`` entry may name, with their parameters."""


def _number(x: Any) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool) and math.isfinite(x)


def _numbers(field: str, kind: str, value: Any, n: int | None = None) -> list:
    if not isinstance(value, list) or not value or not all(_number(v) for v in value):
        raise ConfigError(f"{kind} needs a non-empty list of numbers, got {value!r} "
                          f"(allowed: {DISTRIBUTIONS[kind]})", field=field)
    if n is not None and len(value) != n:
        raise ConfigError(f"{kind} needs [lo, hi], got {value!r}", field=field)
    return value


@dataclass(frozen=True)
class Distribution:
    """One ``[monte_carlo]`` entry or a grid ``scale`` axis' value.

    Attributes
    ----------
    kind : str
        A key of :data:`DISTRIBUTIONS`, or ``'factor'`` (one fixed factor of a grid scale).
    args : tuple
        Its parameters: (r,), (lo, hi), the values or the factors.
    """

    kind: str
    args: tuple

    def sample(self, rng: np.random.Generator, base: Any) -> Any:
        """A value for an item whose own value of the key is ``base`` (number or list).

        Parameters
        ----------
        rng : numpy.random.Generator
            The draws' generator (:func:`sample_rng`); None will do for ``'factor'``.
        base : number or list of numbers
            The item's own value of the key.
        """
        if self.kind == "choice":
            return self.args[int(rng.integers(len(self.args)))]
        if self.kind == "scale":
            return scaled(base, self.args[int(rng.integers(len(self.args)))])
        if self.kind == "factor":
            return scaled(base, self.args[0])
        if self.kind == "rel":
            r = self.args[0]
            if isinstance(base, list | tuple):
                return [float(b * f) for b, f in zip(base, rng.uniform(1 - r, 1 + r, len(base)))]
            return float(base * rng.uniform(1 - r, 1 + r))
        lo, hi = self.args
        integer = isinstance(base, int) and not isinstance(base, bool)
        if self.kind == "uniform":
            if integer or (isinstance(lo, int) and isinstance(hi, int)):
                return int(rng.integers(lo, hi + 1))
            return float(rng.uniform(lo, hi))
        value = float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
        return round(value) if integer else value


def scaled(base: Any, factor: float) -> Any:
    """``base`` (a number or a list of numbers) times ``factor``; an int stays an int.

    Parameters
    ----------
    base : number or list of numbers
    factor : float
    """
    if isinstance(base, list | tuple):
        return [float(b * factor) for b in base]
    if isinstance(base, int) and not isinstance(base, bool):
        return round(base * factor)
    return float(base * factor)


def parse_distribution(field: str, value: Any) -> Distribution:
    """Read a ``[monte_carlo]`` entry (``{ rel = 0.1 }``, ``{ uniform = [lo, hi] }`` ...).

    Parameters
    ----------
    field : str
        The spec field, for the error.
    value : Any
        The entry as read from TOML.

    Raises
    ------
    ConfigError
        Of ``field``: not a one-key table, an unknown distribution or bad parameters; the
        message lists the distributions.
    """
    allowed = "; ".join(DISTRIBUTIONS.values())
    if not isinstance(value, dict) or len(value) != 1:
        raise ConfigError(f"expected a table naming one distribution, got {value!r} "
                          f"(allowed: {allowed})", field=field)
    ((kind, arg),) = value.items()
    if kind not in DISTRIBUTIONS:
        raise ConfigError(f"unknown distribution {kind!r} (allowed: {allowed})", field=field)
    if kind == "rel":
        if not _number(arg) or not 0 < arg < 1:
            raise ConfigError(f"rel must be a number in (0, 1), got {arg!r}", field=field)
        return Distribution(kind, (float(arg),))
    if kind == "choice":
        if not isinstance(arg, list) or not arg:
            raise ConfigError(f"choice needs a non-empty list of values, got {arg!r}",
                              field=field)
        return Distribution(kind, tuple(arg))
    if kind == "scale":
        return Distribution(kind, tuple(_numbers(field, kind, arg)))
    lo, hi = _numbers(field, kind, arg, 2)
    if lo > hi or (kind == "loguniform" and lo <= 0):
        raise ConfigError(f"{kind} = [{lo}, {hi}] is empty or not positive "
                          f"(allowed: {DISTRIBUTIONS[kind]})", field=field)
    return Distribution(kind, (lo, hi))


def sample_rng(seed: int, sample: int, key: str) -> np.random.Generator:
    """The generator of one (sample, key): the same draws for every grid point, and
    adding samples or keys leaves the others' draws as they were.

    Parameters
    ----------
    seed : int
        The spec's seed.
    sample : int
        Monte-Carlo sample index.
    key : str
        The override key drawn.
    """
    return np.random.default_rng([seed, sample, zlib.crc32(key.encode())])


def relative(dist: Distribution) -> bool:
    """Whether the distribution's values depend on the item's own value of the key."""
    return dist.kind in ("rel", "scale", "factor")


def check_list_key(field: str, dist: Distribution, base: Any) -> None:
    """Absolute distributions give one number: refuse them for a list-valued key.

    Parameters
    ----------
    field : str
        The spec field, for the error.
    dist : Distribution
    base : Any
        The item's own value of the key.

    Raises
    ------
    ConfigError
        ``uniform`` or ``loguniform`` for a list-valued key.
    """
    if isinstance(base, Sequence) and not isinstance(base, str) and dist.kind in (
            "uniform", "loguniform"):
        raise ConfigError(f"{dist.kind} gives one number but the key holds a list of "
                          f"{len(base)}; use rel, scale or choice", field=field)
