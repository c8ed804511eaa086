"""Sweep specs: TOML in the format of docs/conventions.md (section Sweeps), read and checked whole.

A spec has a ``name``, an optional ``description``, a ``[base]`` (task, strategy, ``set``
overrides, optional ``model`` file), an optional ``[grid]`` (the cartesian product of its
axes: override keys, ``task`` and ``strategy``; an axis is a list of values or
``{ scale = [f, ...] }``), an optional ``[monte_carlo]`` (``samples``, ``seed`` and one
distribution an override key, see :mod:`getup.sweep.sampling`) and an optional
``[resources]`` (:class:`Resources`). Shipped specs live in ``getup/data/sweeps`` and are
named like tasks. Every error is a :class:`ConfigError` whose ``field`` names the spec
field (``robustness.toml: grid."contact.kappa"``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from getup.io.limits import ITEMS, SAMPLES, check_count
from getup.io.records import ConfigError, build, data_path, read_toml, shipped_or_path, spec
from getup.sim import DT, DT_RANGE, KICK_MAX
from getup.solve.overrides import all_keys
from getup.solve.plan import load_strategy
from getup.sweep.sampling import Distribution, parse_distribution

TOP_KEYS = ("name", "description", "base", "grid", "monte_carlo", "resources", "simulate")
BASE_KEYS = ("task", "strategy", "set", "model")
AXIS_KEYS = ("task", "strategy")
"""Grid axes that are not overrides."""
ISOLATIONS = ("fork", "spawn")
R = TypeVar("R")


@dataclass(frozen=True)
class Resources:
    """The ``[resources]`` table: how items run.

    Attributes
    ----------
    timeout : float
        Wall-time limit of one item (solve and check), s; ``--timeout`` overrides it.
    isolation : {'fork', 'spawn'}
        'fork': each item a child forked from a warm interpreter on its worker (getup and
        CasADi imported once); 'spawn': a fresh ``python`` per item (about 1-2 s more).
    check : bool
        Re-check every solved item with ``getup check`` (the ``check`` column).
    reports : int
        The worst items that get a ``report.html`` linked from the sweep's report.
    item_reports : bool
        Every item writes its own ``report.html`` (the bench's cells).
    """

    timeout: float = spec(0.0, None, strict_lo=True, default=900.0)
    isolation: str = spec(choices=ISOLATIONS, default="fork")
    check: bool = spec(default=True)
    reports: int = spec(0, None, default=5)
    item_reports: bool = spec(default=False)


@dataclass(frozen=True)
class Simulate:
    """The ``[simulate]`` table: a closed-loop simulation of every solved item's plan.

    Attributes
    ----------
    controller : {'open', 'tvlqr', 'qp'}
    contact : {'nominal', 'sharp'}
        The plant's contact law: the run's, or a sharper one (kappa x4, xdot_hat / 2).
    dt : float
        Step of plant and controller, s.
    samples : int
        0: one simulation (``RUN/sim/<controller>``); n: a Monte Carlo of n perturbed
        plants (``RUN/sim/mc-<controller>``).
    seed : int
    kick : float
        Monte Carlo: the norm of the joint-rate kick, rad/s.
    """

    controller: str = spec(choices=("open", "tvlqr", "qp"), default="qp")
    contact: str = spec(choices=("nominal", "sharp"), default="nominal")
    dt: float = spec(*DT_RANGE, default=DT)
    samples: int = spec(0, None, default=0)
    seed: int = spec(0, None, default=0)
    kick: float = spec(0.0, KICK_MAX, default=0.2)

    def options(self) -> dict[str, Any]:
        """The arguments of :func:`getup.sim.setup_simulation` after the run: those of
        :meth:`args`, as the command line reads them (numbers as floats and ints)."""
        out: dict[str, Any] = {"controller": self.controller, "contact": self.contact,
                               "dt": float(self.dt)}
        if self.samples:
            out.update(samples=int(self.samples), seed=int(self.seed), kick=float(self.kick),
                       jobs=1)
        return out

    def args(self, run: str) -> list[str]:
        """The ``getup simulate`` arguments (after ``getup``) for run folder ``run``."""
        out = ["simulate", run, "--controller", self.controller, "--contact", self.contact,
               "--dt", repr(self.dt)]
        if self.samples:
            out += ["--samples", str(self.samples), "--seed", str(self.seed), "--kick",
                    repr(self.kick), "--jobs", "1"]
        return out


@dataclass(frozen=True)
class Draws:
    """The counts of the ``[monte_carlo]`` table (its other keys are distributions).

    Attributes
    ----------
    samples : int
        Samples per grid point (0: the nominal point only).
    seed : int
    """

    samples: int = spec(0, None, default=0)
    seed: int = spec(0, None, default=0)


@dataclass(frozen=True)
class Axis:
    """One ``[grid]`` axis: ``values`` (absolute) or ``scales`` (factors of the item's own)."""

    key: str
    values: tuple[Any, ...]
    scale: bool = False


@dataclass(frozen=True)
class SweepSpec:
    """A parsed, checked sweep spec.

    Attributes
    ----------
    name, description : str
    path : Path or None
        The spec file (relative task, plan and model paths start at its folder).
    task, strategy : str
        The base task (name or absolute path) and ``FORCES:CONTACTS:STAGES``.
    set : tuple of (str, value)
        The base overrides.
    model : str or None
        A body file (absolute path) for every item, None: the shipped one.
    grid : tuple of Axis
    samples, seed : int
        Monte-Carlo samples per grid point (0: the nominal point only) and the seed.
    distributions : tuple of (str, Distribution)
    resources : Resources
    simulate : Simulate or None
        A closed-loop simulation of every solved item (``[simulate]``), None: none.
    table : dict
        The parsed TOML, for ``sweep.json``.
    """

    name: str
    description: str
    path: Path | None
    task: str
    strategy: str
    set: tuple[tuple[str, Any], ...] = ()
    model: str | None = None
    grid: tuple[Axis, ...] = ()
    samples: int = 0
    seed: int = 0
    distributions: tuple[tuple[str, Distribution], ...] = ()
    resources: Resources = field(default_factory=Resources)
    simulate: Simulate | None = None
    table: dict = field(default_factory=dict)

    @property
    def where(self) -> str:
        """``name.toml: ``, the prefix of the spec's error fields ('' without a file)."""
        return f"{self.path.name}: " if self.path is not None else ""

    def origin(self, key: str) -> str:
        """The spec field that gives ``key``: its grid axis, Monte-Carlo entry or base.set."""
        if key in {a.key for a in self.grid}:
            return f'grid."{key}"'
        if key in dict(self.distributions):
            return f'monte_carlo."{key}"'
        return f'base.set."{key}"'


def sweep_names() -> list[str]:
    """Names of the shipped sweep specs."""
    return sorted(p.stem for p in data_path("sweeps").glob("*.toml"))


def flatten(table: dict[str, Any], keys: list[str], prefix: str = "") -> dict[str, Any]:
    """Dotted keys of nested tables (``weights.qd = 1`` unquoted is ``{weights: {qd: 1}}``):
    a table is a level only where a known key (of ``keys``) goes on below it, else a value
    (a distribution, a scale).

    Parameters
    ----------
    table : dict
        A TOML table.
    keys : list of str
        The known dotted keys.
    prefix : str
        The dotted path of ``table`` itself (ends with ``.``, or '').

    Returns
    -------
    dict
        Dotted key -> value.
    """
    out: dict[str, Any] = {}
    for key, value in table.items():
        level = f"{prefix}{key}."
        if isinstance(value, dict) and any(k.startswith(level) for k in keys):
            out.update(flatten(value, keys, level))
        else:
            out[prefix + key] = value
    return out


def _unknown(table: dict, known: tuple[str, ...], where: str, field: str) -> None:
    for key in table:
        if key not in known:
            raise ConfigError(f"unknown key {key!r} in {where} (allowed: {', '.join(known)})",
                              field=field)


def _relative(path: str, folder: Path | None) -> str:
    """A file path of the spec, relative to the spec's folder, made absolute."""
    p = Path(path)
    return str((folder / p).resolve() if folder is not None and not p.is_absolute() else p)


def _strategy(text: Any, folder: Path | None, field: str) -> str:
    """``FORCES:CONTACTS:STAGES`` checked (the plan is loaded); a plan path made absolute."""
    parts = text.split(":", 2) if isinstance(text, str) else []
    if len(parts) != 3 or not all(parts):
        raise ConfigError(f"{text!r} is not FORCES:CONTACTS:STAGES (e.g. A:F+C:2S)",
                          field=field)
    forces, contacts, stages = parts
    if stages.endswith(".toml"):
        stages = _relative(stages, folder)
    try:
        load_strategy(forces, contacts, stages)
    except ConfigError as exc:
        raise ConfigError(f"{text!r}: {exc}", field=field) from None
    return f"{forces}:{contacts}:{stages}"


def _task(value: Any, folder: Path | None, field: str) -> str:
    from getup.io.task import task_path

    if not isinstance(value, str) or not value:
        raise ConfigError(f"expected a task name or a .toml path, got {value!r}", field=field)
    task = _relative(value, folder) if value.endswith(".toml") else value
    try:
        task_path(task)
    except ConfigError as exc:
        raise ConfigError(exc.message, field=field) from None
    return task


def _record(cls: type[R], table: Any, field_: str, label: str) -> R:
    """The spec table ``table`` (``[label]``) as the record ``cls``, checked by its fields.

    Numbers keep the type the spec wrote them in (an integer stays one), so that the
    ``getup simulate`` arguments, and with them the item keys, say them as written.

    Raises
    ------
    ConfigError
        Of ``field_`` (not a table, an unknown key) or of ``field_.<key>`` (a bad value).
    """
    if not isinstance(table, dict):
        raise ConfigError("expected a table", field=field_)
    _unknown(table, tuple(cls.__dataclass_fields__), label, field_)
    try:
        record = build(cls, table)
    except ConfigError as exc:
        key, _, message = exc.message.partition(": ")
        raise ConfigError(message, field=f"{field_}.{key}") from None
    written = {k: v for k, v in table.items() if isinstance(v, int) and not isinstance(v, bool)}
    return dataclasses.replace(record, **written)


def _count_items(lengths: list[int], samples: int, where: str) -> int:
    """The items of a grid of axes of these lengths x ``samples`` (0: one), refused above
    :data:`getup.io.limits.ITEMS` before any item is made."""
    n = math.prod(lengths) * max(samples, 1)
    if n > ITEMS:
        grid = " x ".join(str(k) for k in lengths) or "1"
        what = f"grid {grid} x {samples} samples" if samples else f"grid {grid}"
        raise ConfigError(f"{n:,} items ({what}), more than {ITEMS:,}: split the sweep",
                          field=f"{where}{'monte_carlo.samples' if samples else 'grid'}")
    return n


def parse_spec(table: dict[str, Any], path: Path | None = None) -> SweepSpec:
    """Check a parsed spec table and build the :class:`SweepSpec`.

    The tables are checked in turn: ``[base]`` (:func:`_base`), ``[grid]`` (:func:`_grid`),
    ``[monte_carlo]`` (:func:`_monte_carlo`), ``[resources]`` and ``[simulate]``
    (:func:`_running`).

    Parameters
    ----------
    table : dict
        The spec as parsed from TOML.
    path : Path, optional
        The spec file: names the fields in messages, and relative paths start at its folder.

    Raises
    ------
    ConfigError
        Of the spec field at fault: an unknown key, a missing name or base, an empty axis,
        a bad distribution, an unknown override key, a bad task or strategy.
    """
    where = f"{path.name}: " if path is not None else ""
    folder = path.parent if path is not None else None
    _unknown(table, TOP_KEYS, "the spec", f"{where}spec")
    name = table.get("name")
    if not isinstance(name, str) or not name:
        raise ConfigError("a sweep needs a name (a string)", field=f"{where}name")
    keys = all_keys()
    task, strategy, base_set, model = _base(table, where, folder, keys)
    grid = _grid(table.get("grid", {}) or {}, where, folder, keys)
    draws, dists = _monte_carlo(table.get("monte_carlo", {}) or {}, grid, where, keys)
    resources, simulate = _running(table, where)
    description = table.get("description", "")
    if not isinstance(description, str):
        raise ConfigError(f"expected a string, got {description!r}", field=f"{where}description")
    return SweepSpec(name, description, path, task, strategy,
                     tuple(base_set.items()), model, tuple(grid), draws.samples, draws.seed,
                     tuple(dists), resources, simulate, table)


def _base(table: dict[str, Any], where: str, folder: Path | None, keys: list[str]
          ) -> tuple[str, str, dict[str, Any], str | None]:
    """The ``[base]`` table checked (and that ``set``, ``[grid]`` and ``[monte_carlo]`` are
    tables): the task, the strategy, the overrides (dotted key -> value) and the body file
    (absolute, loaded once to be refused early; None: the shipped body)."""
    base = table.get("base")
    if not isinstance(base, dict):
        raise ConfigError("missing [base] table (task, strategy, set)", field=f"{where}base")
    _unknown(base, BASE_KEYS, "[base]", f"{where}base")
    task = _task(base.get("task"), folder, f"{where}base.task")
    strategy = _strategy(base.get("strategy", "A:F+C:2S"), folder, f"{where}base.strategy")
    for key in ("set", "grid", "monte_carlo"):
        value = (base if key == "set" else table).get(key)
        if value is not None and not isinstance(value, dict):
            raise ConfigError(f"expected a table of KEY = value, got {value!r}",
                              field=f"{where}{'base.' if key == 'set' else ''}{key}")
    base_set = flatten(base.get("set", {}) or {}, keys)
    for key in base_set:
        if key not in keys:
            raise ConfigError(f"unknown override key (accepted: {', '.join(keys)})",
                              field=f'{where}base.set."{key}"')
    model = base.get("model")
    if model is not None:
        if not isinstance(model, str):
            raise ConfigError(f"expected a .toml path, got {model!r}", field=f"{where}base.model")
        model = _relative(model, folder)
        from getup.model.params import load_model

        try:
            load_model(model)  # a missing or bad body fails here, before any item
        except ConfigError as exc:
            raise ConfigError(str(exc), field=f"{where}base.model") from None
    return task, strategy, base_set, model


def _grid(table: dict[str, Any], where: str, folder: Path | None, keys: list[str]
          ) -> list[Axis]:
    """The ``[grid]`` axes in order, each checked (and the items they make counted,
    :func:`_count_items`, as each is added)."""
    grid: list[Axis] = []
    for key, values in flatten(table, keys).items():
        field_ = f'{where}grid."{key}"'
        if key not in keys and key not in AXIS_KEYS:
            raise ConfigError(f"unknown axis (accepted: task, strategy, {', '.join(keys)})",
                              field=field_)
        scale = isinstance(values, dict)
        if scale:
            if set(values) != {"scale"} or not isinstance(values["scale"], list):
                raise ConfigError(f"an axis is a list of values or {{ scale = [f, ...] }}, "
                                  f"got {values!r}", field=field_)
            values = values["scale"]
            parse_distribution(field_, {"scale": values})
        if not isinstance(values, list):
            raise ConfigError(f"an axis is a list of values, got {values!r}", field=field_)
        if not values:
            raise ConfigError("empty axis (give at least one value)", field=field_)
        _count_items([*(len(a.values) for a in grid), len(values)], 0, where)
        if key == "task":
            values = [_task(v, folder, field_) for v in values]
        elif key == "strategy":
            values = [_strategy(v, folder, field_) for v in values]
        grid.append(Axis(key, tuple(values), scale))
    return grid


def _monte_carlo(table: dict[str, Any], grid: list[Axis], where: str, keys: list[str]
                 ) -> tuple[Draws, list[tuple[str, Distribution]]]:
    """The ``[monte_carlo]`` table: its counts (:class:`Draws`, the items counted with the
    grid's) and one distribution an override key that is not a grid axis."""
    mc = dict(table)
    counts = {k: mc.pop(k) for k in tuple(Draws.__dataclass_fields__) if k in mc}
    draws = _record(Draws, counts, f"{where}monte_carlo", "[monte_carlo]")
    _count_items([len(a.values) for a in grid], draws.samples, where)
    if mc and not draws.samples:
        raise ConfigError(f"distributions of {', '.join(mc)} with samples = 0 (no draw would "
                          f"be made): give samples >= 1, or leave the table out",
                          field=f"{where}monte_carlo.samples")
    dists = []
    for key, value in flatten(mc, keys).items():
        field_ = f'{where}monte_carlo."{key}"'
        if key not in keys:
            raise ConfigError(f"unknown override key (accepted: {', '.join(keys)})",
                              field=field_)
        if key in {a.key for a in grid}:
            raise ConfigError("is also a grid axis (give it in one place)", field=field_)
        dists.append((key, parse_distribution(field_, value)))
    return draws, dists


def _running(table: dict[str, Any], where: str) -> tuple[Resources, Simulate | None]:
    """The ``[resources]`` and ``[simulate]`` tables as records (a finite timeout; a
    simulation's samples within :data:`getup.io.limits.SAMPLES`)."""
    resources = _record(Resources, table.get("resources", {}), f"{where}resources",
                        "[resources]")
    simulate = table.get("simulate")
    if simulate is not None:
        simulate = _record(Simulate, simulate, f"{where}simulate", "[simulate]")
        if simulate.samples:
            check_count(simulate.samples, f"{where}simulate.samples", SAMPLES)
    if not resources.timeout < float("inf"):
        raise ConfigError(f"must be a positive number of seconds, got {resources.timeout}",
                          field=f"{where}resources.timeout")
    return resources, simulate


def load_spec(name_or_path: str | Path) -> SweepSpec:
    """A shipped sweep spec by name (``robustness``) or a spec file by path.

    Raises
    ------
    ConfigError
        ``field="spec"`` for an unknown name or an unreadable file; else see
        :func:`parse_spec`.
    """
    path = shipped_or_path(name_or_path, "sweeps", "unknown sweep spec", "spec")
    try:
        table = read_toml(path)
    except ConfigError as exc:
        raise ConfigError(exc.message, field="spec") from None
    return parse_spec(table, path.resolve())
