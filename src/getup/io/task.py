"""Tasks as data: start and goal poses, horizon, weights, bounds and the contact set F.

A task is a frozen :class:`Task` loaded from a TOML file; the four tasks of the paper ship
in ``getup/data/tasks`` (``getup tasks`` lists them) and a user can pass a path to their own.
``--set key=value`` overrides go through :func:`apply_overrides`, which validates like a file.
"""

from __future__ import annotations

import copy
import dataclasses
import os
import re
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from getup.io.names import JOINT_NAMES, NLINK
from getup.io.outputs import write_file
from getup.io.records import ConfigError, build, data_path, read_toml, shipped_or_path, spec
from getup.io.run_fields import T_MAX


@dataclass(frozen=True)
class Weights:
    """Cost weights of the quadratic objective (paper Sec. II-G), all summed over time:

    J = sum_k h [ sum_j u[j] u_kj^2 + qd |qd|^2 + dqd |(qd_(k+1) - qd_k) / h|^2
                  + du |(u_(k+1) - u_k) / h|^2 ].
    """

    u: tuple[float, ...] = spec(0.0, 1e6, unit="1/(N^2 m^2 s)", length=NLINK)
    qd: float = spec(0.0, 1e6, unit="s/rad^2")
    dqd: float = spec(0.0, 1e6, unit="s^3/rad^2")
    du: float = spec(0.0, 1e6, unit="s/(N^2 m^2)")


@dataclass(frozen=True)
class Bounds:
    """Box bounds: human joint ranges, rate and torque limits."""

    q_min: tuple[float, ...] = spec(-10.0, 10.0, unit="rad", length=NLINK)
    q_max: tuple[float, ...] = spec(-10.0, 10.0, unit="rad", length=NLINK)
    qd_max: float = spec(0.0, 1e3, unit="rad/s", strict_lo=True)
    u_max: tuple[float, ...] = spec(0.0, 1e5, unit="N m", strict_lo=True, length=NLINK)

    def validate(self, prefix: str = "") -> None:
        """Each joint range must be non-empty."""
        for j, (lo, hi) in enumerate(zip(self.q_min, self.q_max)):
            if lo >= hi:
                raise ConfigError(f"{prefix}q_min[{j}]: {lo:g} is not below q_max[{j}] = {hi:g}")


@dataclass(frozen=True)
class PoseMargins:
    """Margins of the static equilibrium solve of ``getup poses`` (the ``[poses]`` table).

    Attributes
    ----------
    fn_min : float
        Least foot normal force fn0, N (70 N is about a tenth of the body's weight).
    cop_margin : float
        Least distance of the centre of pressure from heel and toe, m.
    clearance : float
        Least height of the joints outside F above the ground, m.
    fc_min : float
        Least normal force at each joint of F that touches in the nominal pose, N.
    reach : float
        Largest change of any joint angle from the nominal pose, rad.
    torque_weight : float
        Weight of the holding torques (scaled by 100 N m) against |q - q_nominal|^2, -.
    """

    fn_min: float = spec(0.0, 1e5, unit="N", default=70.0)
    cop_margin: float = spec(0.0, 1.0, unit="m", default=0.02)
    clearance: float = spec(0.0, 1.0, unit="m", default=0.02)
    fc_min: float = spec(0.0, 1e5, unit="N", default=30.0)
    reach: float = spec(0.0, 3.2, unit="rad", strict_lo=True, default=0.2)
    torque_weight: float = spec(0.0, 1e6, default=1e-2)


@dataclass(frozen=True)
class Task:
    """One planning task.

    Attributes
    ----------
    name, description : str
    T : float
        Time horizon, s.
    N : int
        Number of intervals of the final (dynamic) stage.
    active_contacts : tuple of int
        The set F (1-based: 1 knee, 2 hip, 3 shoulder, 4 elbow, 5 hand) modelled in F+C.
    q_start, q_goal : tuple of 5 floats
        Start and goal poses (relative joint angles, rad), static equilibria computed by
        ``getup poses --write`` from the nominal poses below.
    q_start_nominal, q_goal_nominal : tuple of 5 floats
        The hand-chosen poses the equilibrium solve starts from, rad.
    goal_tol : float
        Half-width of the box around q_goal that q_N must reach, rad.
    weights : Weights
    bounds : Bounds
    poses : PoseMargins
        Margins of ``getup poses``; the defaults unless the file has a ``[poses]`` table.
    """

    name: str = spec()
    description: str = spec()
    T: float = spec(0.0, T_MAX, unit="s", strict_lo=True)
    N: int = spec(4, 2000)
    active_contacts: tuple[int, ...] = spec(1, NLINK)
    q_start: tuple[float, ...] = spec(-10.0, 10.0, unit="rad", length=NLINK)
    q_goal: tuple[float, ...] = spec(-10.0, 10.0, unit="rad", length=NLINK)
    q_start_nominal: tuple[float, ...] = spec(-10.0, 10.0, unit="rad", length=NLINK)
    q_goal_nominal: tuple[float, ...] = spec(-10.0, 10.0, unit="rad", length=NLINK)
    goal_tol: float = spec(0.0, 1.0, unit="rad", strict_lo=True)
    weights: Weights = dataclasses.field()
    bounds: Bounds = dataclasses.field()
    poses: PoseMargins = dataclasses.field(default_factory=PoseMargins)

    def validate(self, prefix: str = "") -> None:
        """Contacts are distinct, at least one; both poses lie inside the joint bounds."""
        if not self.active_contacts:
            raise ConfigError(f"{prefix}active_contacts: empty; the set F needs at least one "
                              f"of 1..{NLINK} (1 knee, 2 hip, 3 shoulder, 4 elbow, 5 hand)")
        if len(set(self.active_contacts)) != len(self.active_contacts):
            raise ConfigError(f"{prefix}active_contacts: repeated index in {self.active_contacts}")
        for key in ("q_start", "q_goal"):
            for j, v in enumerate(getattr(self, key)):
                lo, hi = self.bounds.q_min[j], self.bounds.q_max[j]
                if not lo <= v <= hi:
                    raise ConfigError(f"{prefix}{key}[{j}]: {v:g} rad is outside the joint range "
                                      f"[{lo:g}, {hi:g}] of the {JOINT_NAMES[j]}")


def task_names() -> list[str]:
    """Names of the tasks shipped with getup (T1..T4)."""
    return sorted(p.stem for p in data_path("tasks").glob("*.toml"))


def is_shipped_task(path: str | Path) -> bool:
    """Whether ``path`` is one of the task files shipped with getup (T1-T4)."""
    return Path(path).resolve().parent == data_path("tasks").resolve()


def task_path(name_or_path: str | Path) -> Path:
    """The file :func:`load_task` reads: a shipped task by name, or the user's .toml path.

    Raises
    ------
    ConfigError
        An unknown task name (the message lists the shipped ones).
    """
    return shipped_or_path(name_or_path, "tasks", "unknown task", "task")


def _task_table(name_or_path: str | Path) -> tuple[dict[str, Any], Path]:
    path = task_path(name_or_path)
    return read_toml(path), path


def parse_override(text: str) -> tuple[str, Any]:
    """Split ``key=value``; the value is read as a TOML value (``5``, ``0.1``, ``[1, 2]``)."""
    if "=" not in text:
        raise ConfigError(f"{text!r}: expected key=value", field="overrides")
    key, raw = (s.strip() for s in text.split("=", 1))
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw  # a bare word: let the field's type check reject or accept it
    return key, value


def parse_overrides(texts: Sequence[str], keys: Sequence[str]) -> list[tuple[str, Any]]:
    """:func:`parse_override` of each text, each key one of ``keys`` and given once.

    Parameters
    ----------
    texts : sequence of str
        ``key=value`` strings.
    keys : sequence of str
        The accepted keys.

    Returns
    -------
    list of (str, Any)
        (key, value) pairs in the order given.

    Raises
    ------
    ConfigError
        ``field="overrides"``: not a list of strings (a single string is refused, not
        split), not ``key=value``, a key not in ``keys`` (the message lists them), or a key
        given twice.
    """
    if isinstance(texts, str | bytes) or not isinstance(texts, Sequence):
        raise ConfigError(f"expected a list of KEY=VALUE strings, got {texts!r} (a single "
                          f"override is a list of one: [{texts!r}])", field="overrides")
    parsed, seen = [], set()
    for text in texts:
        if not isinstance(text, str):
            raise ConfigError(f"{text!r}: expected a KEY=VALUE string", field="overrides")
        key, value = parse_override(text)
        if key not in keys:
            raise ConfigError(f"unknown key (accepted: {', '.join(keys)})", field="overrides",
                              key=key)
        if key in seen:
            raise ConfigError("given twice", field="overrides", key=key)
        seen.add(key)
        parsed.append((key, value))
    return parsed


def apply_overrides(table: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """A copy of the task table with dotted ``key=value`` overrides applied.

    Parameters
    ----------
    table : dict
        A task table as read from TOML; it is not modified.
    overrides : list of str
        ``key=value`` strings with dotted keys (``weights.qd=0.1``).

    Raises
    ------
    ConfigError
        A key that :func:`override_keys` does not list (the message lists those it does), or
        a key given twice.
    """
    table = copy.deepcopy(table)
    for key, value in parse_overrides(overrides, override_keys()):
        node = table
        parts = key.split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
            if not isinstance(node, dict):
                raise ConfigError(f"{part} is not a table in the task file", field="overrides",
                                  key=key)
        node[parts[-1]] = value
    return table


def override_keys() -> list[str]:
    """Every key ``--set`` accepts, dotted (from the Task dataclass)."""
    subs = {"weights": Weights, "bounds": Bounds}
    keys = []
    for f in dataclasses.fields(Task):
        if f.name in subs:
            keys += [f"{f.name}.{g.name}" for g in dataclasses.fields(subs[f.name])]
        elif f.name not in ("name", "description", "q_start_nominal", "q_goal_nominal",
                            "poses"):  # labels, and what only `getup poses` reads
            keys.append(f.name)
    return keys


def _from_overrides(exc: ConfigError, path: Path, overrides: list[str]) -> ConfigError:
    """``exc`` said of the override that gave the bad value, if one did, not of the file."""
    text, prefix = str(exc), f"{path.name}: "
    if text.startswith(prefix):
        rest = text[len(prefix):]
        field = rest.split(":", 1)[0].split("[", 1)[0]
        keys = tuple(parse_override(o)[0] for o in overrides)
        if field in keys:
            return ConfigError(rest, overrides=(field,), direct=True)
        if keys:  # a check across fields, which an override may have broken
            return ConfigError(text, overrides=keys)
    return exc


def load_task(name_or_path: str | Path, overrides: list[str] | None = None) -> Task:
    """Load a shipped task by name (``T1``) or a user's task file by path, with overrides.

    Parameters
    ----------
    name_or_path : str or Path
        A shipped task's name (``T1`` ... ``T4``) or the path of a task ``.toml``
        (docs/method.md, "Tasks and poses").
    overrides : list of str, optional
        ``KEY=VALUE`` strings, as ``getup solve --set`` takes them (``["N=60",
        "weights.qd=0.15", "q_goal=[0, 0, 0, 0, 0]"]``); the keys are listed by
        ``getup solve --help``. A key may appear once. A list even for one override: a
        single string (``"N=60"``) is refused with a ConfigError.

    Returns
    -------
    Task
        The task, validated (SI units: T in s, angles in rad, weights as in the file).

    Raises
    ------
    ConfigError
        Unknown task, malformed TOML, unknown or repeated ``--set`` key, a value out of range
        (said of the override when one gave it), or a user's task file that
        takes a shipped task's name.
    """
    if not isinstance(name_or_path, str | os.PathLike):
        raise ConfigError(f"expected a task name or a path, got {name_or_path!r}", field="task")
    table, path = _task_table(name_or_path)
    if overrides is not None:
        table = apply_overrides(table, overrides)
    try:
        task = build(Task, table, prefix=f"{path.name}: ")
    except ConfigError as exc:
        raise _from_overrides(exc, path, overrides or []) from None
    if task.name in task_names() and not is_shipped_task(path):
        raise ConfigError(f"{path.name}: name: {task.name!r} is the name of a shipped task "
                          f"(run folders, bench rows and the paper's columns go by it); give "
                          f"this task a name of its own")
    return task


def write_poses(path: str | Path, q_start, q_goal) -> None:
    """Rewrite the ``q_start = [...]`` and ``q_goal = [...]`` lines of a task file in place
    (through a temporary sibling renamed over it: the rest of the file is kept as it is).

    Parameters
    ----------
    path : str or Path
        The task ``.toml`` file.
    q_start, q_goal : sequence of float, length 5
        Joint angles, rad (written with 6 decimals).
    """
    path = Path(path)
    text = path.read_text()
    for key, q in (("q_start", q_start), ("q_goal", q_goal)):
        line = f"{key} = [{', '.join(f'{v:.6f}' for v in q)}]"
        text, n = re.subn(rf"^{key} = \[[^\]]*\]", line, text, count=1, flags=re.M)
        if n != 1:
            raise ConfigError(f"{path.name}: {key}: no line '{key} = [...]' to rewrite")
    write_file(path.resolve(), lambda tmp: tmp.write_text(text))  # never half a file
