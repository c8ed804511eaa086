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

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from getup.io.records import ConfigError, data_path, read_toml, shipped_or_path
from getup.sim import DT, DT_RANGE, KICK_MAX
from getup.solve.overrides import all_keys
from getup.solve.plan import load_strategy
from getup.sweep.sampling import Distribution, parse_distribution

TOP_KEYS = ("name", "description", "base", "grid", "monte_carlo", "resources", "simulate")
BASE_KEYS = ("task", "strategy", "set", "model")
AXIS_KEYS = ("task", "strategy")
"""Grid axes that are not overrides."""
ISOLATIONS = ("fork", "spawn")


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

    timeout: float = 900.0
    isolation: str = "fork"
    check: bool = True
    reports: int = 5
    item_reports: bool = False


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

    controller: str = "qp"
    contact: str = "nominal"
    dt: float = DT
    samples: int = 0
    seed: int = 0
    kick: float = 0.2

    def args(self, run: str) -> list[str]:
        """The ``getup simulate`` arguments (after ``getup``) for run folder ``run``."""
        out = ["simulate", run, "--controller", self.controller, "--contact", self.contact,
               "--dt", repr(self.dt)]
        if self.samples:
            out += ["--samples", str(self.samples), "--seed", str(self.seed), "--kick",
                    repr(self.kick), "--jobs", "1"]
        return out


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
        A body model file (absolute path) for every item, None: the shipped one.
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


def _resources(table: Any, where: str) -> Resources:
    if not isinstance(table, dict):
        raise ConfigError("expected a table", field=f"{where}resources")
    keys = tuple(Resources.__dataclass_fields__)
    _unknown(table, keys, "[resources]", f"{where}resources")
    res = Resources(**table)
    kinds = {"timeout": (int, float), "isolation": str, "check": bool, "reports": int,
             "item_reports": bool}
    for key, kind in kinds.items():
        value = getattr(res, key)
        if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
            raise ConfigError(f"expected {kind}, got {value!r}", field=f"{where}resources.{key}")
    if not 0 < res.timeout < float("inf"):
        raise ConfigError(f"must be a positive number of seconds, got {res.timeout}",
                          field=f"{where}resources.timeout")
    if res.reports < 0:
        raise ConfigError(f"expected an integer >= 0, got {res.reports}",
                          field=f"{where}resources.reports")
    if res.isolation not in ISOLATIONS:
        raise ConfigError(f"{res.isolation!r} is not one of {', '.join(ISOLATIONS)}",
                          field=f"{where}resources.isolation")
    return res


def _simulate(table: Any, where: str) -> Simulate | None:
    """The ``[simulate]`` table checked (None when the spec has none)."""
    if table is None:
        return None
    field_ = f"{where}simulate"
    if not isinstance(table, dict):
        raise ConfigError("expected a table", field=field_)
    _unknown(table, tuple(Simulate.__dataclass_fields__), "[simulate]", field_)
    sim = Simulate(**table)
    if sim.controller not in ("open", "tvlqr", "qp"):
        raise ConfigError(f"{sim.controller!r} is not one of open, tvlqr, qp",
                          field=f"{field_}.controller")
    if sim.contact not in ("nominal", "sharp"):
        raise ConfigError(f"{sim.contact!r} is not one of nominal, sharp",
                          field=f"{field_}.contact")
    for key, (lo, hi) in (("dt", DT_RANGE), ("kick", (0.0, KICK_MAX))):
        value = getattr(sim, key)
        if isinstance(value, bool) or not isinstance(value, int | float) or not lo <= value <= hi:
            raise ConfigError(f"{value!r} is outside the allowed range [{lo:g}, {hi:g}]",
                              field=f"{field_}.{key}")
    for key in ("samples", "seed"):
        value = getattr(sim, key)
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise ConfigError(f"expected an integer >= 0, got {value!r}",
                              field=f"{field_}.{key}")
    return sim


def parse_spec(table: dict[str, Any], path: Path | None = None) -> SweepSpec:
    """Check a parsed spec table and build the :class:`SweepSpec`.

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
    base = table.get("base")
    if not isinstance(base, dict):
        raise ConfigError("missing [base] table (task, strategy, set)", field=f"{where}base")
    _unknown(base, BASE_KEYS, "[base]", f"{where}base")
    task = _task(base.get("task"), folder, f"{where}base.task")
    strategy = _strategy(base.get("strategy", "A:F+C:2S"), folder, f"{where}base.strategy")
    keys = all_keys()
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
    grid = []
    for key, values in flatten(table.get("grid", {}) or {}, keys).items():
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
        if key == "task":
            values = [_task(v, folder, field_) for v in values]
        elif key == "strategy":
            values = [_strategy(v, folder, field_) for v in values]
        grid.append(Axis(key, tuple(values), scale))
    mc = dict(table.get("monte_carlo", {}) or {})
    samples, seed = mc.pop("samples", 0), mc.pop("seed", 0)
    for key, value in (("samples", samples), ("seed", seed)):
        if not isinstance(value, int) or isinstance(value, bool) or value < 0:
            raise ConfigError(f"expected an integer >= 0, got {value!r}",
                              field=f"{where}monte_carlo.{key}")
    if mc and not samples:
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
    resources = _resources(table.get("resources", {}), where)
    description = table.get("description", "")
    if not isinstance(description, str):
        raise ConfigError(f"expected a string, got {description!r}", field=f"{where}description")
    return SweepSpec(name, description, path, task, strategy,
                     tuple(base_set.items()), model, tuple(grid), samples, seed, tuple(dists),
                     resources, _simulate(table.get("simulate"), where), table)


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
