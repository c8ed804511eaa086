"""Sweep items: one solve each, as plain data a worker can take, keyed by a hash.

:func:`expand` turns a :class:`~getup.sweep.spec.SweepSpec` into its items (grid points x
Monte-Carlo samples), resolving relative entries against each item's own task, body and
contact law, and checks every item as ``getup solve`` would (a bad value is blamed on the
spec field that gave it). An :class:`Item` holds only strings and numbers; its ``key`` is
the SHA-256 of its spec, the digests of the files it reads and the getup version.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import itertools
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from getup._version import __version__
from getup.io.records import ConfigError, data_path, read_toml
from getup.io.task import load_task, parse_override, task_path
from getup.model.params import ContactParams, ModelParams, load_model
from getup.solve.overrides import (
    CONTACT_PREFIX,
    MODEL_PREFIX,
    apply_model,
    plan_laws,
    split_overrides,
)
from getup.solve.plan import load_strategy, plan_files
from getup.sweep.sampling import Distribution, check_list_key, sample_rng
from getup.sweep.spec import Simulate, SweepSpec


def toml_value(value: Any) -> str:
    """A value as TOML text (numbers in full precision, lists, strings, booleans)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, int):
        return str(value)
    return json.dumps(str(value))


def _digest(path: Path) -> str:
    """SHA-256 prefix of a TOML file's parsed content (its comments and layout do not
    count), cached while the file's size and mtime stay."""
    st = path.stat()
    return _digest_of(str(path.resolve()), st.st_size, st.st_mtime_ns)


@functools.lru_cache(maxsize=256)
def _digest_of(path: str, size: int, mtime_ns: int) -> str:
    table = read_toml(path)
    return hashlib.sha256(json.dumps(table, sort_keys=True, default=str).encode()).hexdigest()[:16]


@dataclass(frozen=True)
class Item:
    """One solve of a sweep.

    Attributes
    ----------
    task : str
        Shipped task name or absolute .toml path.
    strategy : str
        ``FORCES:CONTACTS:STAGES``.
    set : tuple of str
        ``key=value`` overrides as ``getup solve --set`` takes them (task, model.*, contact.*).
    model : str or None
        Body file, None: the shipped one.
    poses : bool
        Recompute q_start and q_goal for this body and final-stage law before the solve
        (the item changes the body or the contact law).
    params : tuple of (str, value)
        The varied parameters as the results row shows them (spec key, value).
    repeat : int
        Repeat index (1-based) of an otherwise identical item (the bench's repeats).
    folder : str
        Run folder relative to the sweep folder; '' gives ``runs/<task>-<strategy>-<key>``.
    digests : tuple of str
        SHA-256 prefixes of the parsed task, stage plan and model files (part of the key:
        a changed value changes the item, a changed comment does not).
    simulate : tuple of (str, value)
        The fields of the spec's ``[simulate]`` (:class:`getup.sweep.spec.Simulate`), as
        written: the solved plan is then played on the simulated plant; () for none.
    """

    task: str
    strategy: str
    set: tuple[str, ...] = ()
    model: str | None = None
    poses: bool = False
    params: tuple[tuple[str, Any], ...] = ()
    repeat: int = 1
    folder: str = ""
    digests: tuple[str, ...] = field(default=())
    simulate: tuple[tuple[str, Any], ...] = ()

    @property
    def key(self) -> str:
        """16 hex digits of SHA-256 over the item's spec, file digests and getup version."""
        spec = {"task": self.task, "strategy": self.strategy, "set": list(self.set),
                "model": self.model, "poses": self.poses, "repeat": self.repeat,
                "digests": list(self.digests), "getup": __version__}
        if self.simulate:  # as the equivalent ``getup simulate`` arguments
            spec["simulate"] = Simulate(**dict(self.simulate)).args("")[2:]
        return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:16]

    @property
    def run(self) -> str:
        """The run folder, relative to the sweep folder."""
        if self.folder:
            return self.folder
        forces, contacts, stages = self.strategy.split(":", 2)
        name = Path(stages).stem if stages.endswith(".toml") else stages
        task = Path(self.task).stem if self.task.endswith(".toml") else self.task
        return f"runs/{task}-{forces}-{contacts.replace('+', '')}-{name}-{self.key}"

    def record(self) -> dict[str, Any]:
        """Plain data for the worker and the journal (``key`` and ``run`` included)."""
        out = asdict(self)
        out["params"] = [list(p) for p in self.params]
        out.update(key=self.key, run=self.run)
        return out


def make_item(task: str, strategy: str, overrides: list[str], model: str | None = None, *,
              params: tuple = (), repeat: int = 1, folder: str = "") -> Item:
    """An item with the digests of its files; poses recomputed when the physics changes.

    Parameters
    ----------
    task : str
        Shipped task name or .toml path.
    strategy : str
        ``FORCES:CONTACTS:STAGES``.
    overrides : list of str
        ``key=value`` overrides (task, model.*, contact.*).
    model : str or None
        Body file; None: the shipped one.
    params : tuple of (str, value)
        The varied parameters as the results row shows them.
    repeat : int
        Repeat index, 1-based.
    folder : str
        Run folder relative to the sweep folder; '': named from the item.

    Returns
    -------
    Item
    """
    stages = strategy.split(":", 2)[2]
    files = (task_path(task), *plan_files(stages),
             Path(model) if model else data_path("model.toml"))
    split = split_overrides(overrides)
    return Item(task, strategy, tuple(overrides), model, split.physics, tuple(params), repeat,
                folder, tuple(_digest(p) for p in files))


def check_item(item: Item) -> tuple[Any, ModelParams, list[ContactParams]]:
    """Load the item as ``getup solve`` would: (task, body, stage laws).

    Raises
    ------
    ConfigError
        As ``getup solve`` raises it for the same task, strategy and ``--set``.
    """
    split = split_overrides(list(item.set))
    model = apply_model(_model(item.model, item.digests), split.model)
    task = load_task(item.task, list(split.task))
    laws = plan_laws(_plan(item.strategy, item.digests), split.contact)
    return task, model, laws


def grid_size(item: Item) -> int:
    """The item's final grid N (its ``N`` override, else its task's).

    Items run largest first (:func:`getup.sweep.run.run_items`): solve time grows with N, and a
    long solve that starts last leaves the other workers idle at the end of a sweep. Read
    from the override text and the task file's N (once per file), not by loading every
    item's task: 4000 items took 7.4 s that way.
    """
    given = dict(parse_override(text) for text in item.set).get("N")
    if given is None:
        return _task_grid(item.task, item.digests)
    if isinstance(given, int) and not isinstance(given, bool):
        return given
    return load_task(item.task, list(split_overrides(list(item.set)).task)).N  # its error


@functools.lru_cache(maxsize=64)
def _task_grid(task: str, digests: tuple[str, ...]) -> int:
    """The N of a task file, loaded once for these file digests."""
    return load_task(task).N


@functools.lru_cache(maxsize=64)
def _model(path: str | None, digests: tuple[str, ...]) -> ModelParams:
    """The body file, loaded once for these file digests."""
    return load_model(path)


@functools.lru_cache(maxsize=64)
def _plan(strategy: str, digests: tuple[str, ...]):
    """The strategy's stage plan, loaded (and its IPOPT options checked) once."""
    forces, contacts, stages = strategy.split(":", 2)
    return load_strategy(forces, contacts, stages).plan


def own_value(key: str, task: Any, model: ModelParams, law: ContactParams) -> Any:
    """The item's value of an override key: of its task, body or final-stage law.

    Parameters
    ----------
    key : str
        An override key: a task key (dotted), ``model.<field>`` or ``contact.<field>``.
    task : Task
    model : ModelParams
    law : ContactParams
        The final stage's contact law.

    Returns
    -------
    Any
        The value, a tuple as a list.
    """
    if key.startswith(MODEL_PREFIX):
        value = getattr(model, key.removeprefix(MODEL_PREFIX))
    elif key.startswith(CONTACT_PREFIX):
        value = getattr(law, key.removeprefix(CONTACT_PREFIX))
    else:
        value = task
        for part in key.split("."):
            value = getattr(value, part)
    return list(value) if isinstance(value, tuple) else value


def _is_spec_error(exc: ConfigError, where: str) -> bool:
    """Whether ``exc`` already names a spec field."""
    return exc.field is not None and any(exc.field.startswith(where + s)
                                         for s in ("grid.", "monte_carlo.", "base."))


def _blame(spec: SweepSpec, exc: ConfigError, keys: list[str]) -> ConfigError:
    """``exc`` of a checked item said of the spec field that gave the bad value."""
    where = spec.where
    key = exc.key or (exc.overrides[0] if exc.overrides else None)
    if key is None:
        key = next((k for k in keys if str(exc).startswith(k)), None)
    field_ = where + (spec.origin(key) if key else "base")
    text = exc.message if exc.key else str(exc).split(" (given as an override)")[0]
    return ConfigError(text, field=field_)


def expand(spec: SweepSpec, check: bool = True) -> list[Item]:
    """Every item of the spec: grid points (cartesian, in the spec's order) x samples.

    Parameters
    ----------
    spec : SweepSpec
    check : bool
        Load every item as ``getup solve`` would (:func:`check_item`).

    Raises
    ------
    ConfigError
        Of the spec field behind a bad item (a value out of range, a wrong length ...).
    """
    axes = list(spec.grid)
    points = itertools.product(*[a.values for a in axes]) if axes else [()]
    samples = range(spec.samples) if spec.samples else [None]
    items = []
    for point in points:
        task, strategy = spec.task, spec.strategy
        fixed = dict(spec.set)
        rel: list[tuple[str, Distribution, Any]] = []
        params = []
        for axis, value in zip(axes, point):
            if axis.key == "task":
                task = value
            elif axis.key == "strategy":
                strategy = value
            elif axis.scale:
                rel.append((axis.key, Distribution("factor", (value,)), None))
            else:
                fixed[axis.key] = value
            params.append((axis.key, f"x{value:g}" if axis.scale else value))
        for sample in samples:
            values = dict(fixed)
            texts = [f"{k}={toml_value(v)}" for k, v in values.items()]
            try:
                own = check_item(make_item(task, strategy, texts, spec.model)) if (
                    rel or sample is not None) else None
                drawn = []
                for key, dist, _ in rel:
                    values[key] = dist.sample(None, own_value(key, *own[:2], own[2][-1]))
                if sample is not None:
                    for key, dist in spec.distributions:
                        base = own_value(key, *own[:2], own[2][-1])
                        check_list_key(f'{spec.where}monte_carlo."{key}"', dist, base)
                        values[key] = dist.sample(sample_rng(spec.seed, sample, key), base)
                        drawn.append((key, values[key]))
                texts = [f"{k}={toml_value(v)}" for k, v in values.items()]
                extra = (("sample", sample),) if sample is not None else ()
                item = make_item(task, strategy, texts, spec.model,
                                 params=(*params, *extra, *drawn))
                if check:
                    check_item(item)
            except ConfigError as exc:
                if _is_spec_error(exc, spec.where):
                    raise
                raise _blame(spec, exc, list(values)) from None
            if spec.simulate is not None:
                item = dataclasses.replace(
                    item, simulate=tuple(dataclasses.asdict(spec.simulate).items()))
            items.append(item)
    return items
