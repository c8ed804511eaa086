"""What the checker reads from ``summary.json``, validated on its own (the run folder).

Every field is checked here, with the planner's code out of the loop: a tampered or
foreign summary is refused with a :class:`SummaryError` that names the field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from getup.io.names import NLINK
from getup.io.runs import RunFormatError


class SummaryError(RunFormatError):
    """A ``summary.json`` entry the checker cannot judge a run by; the message names it."""


@dataclass(frozen=True)
class Body:
    """The humanoid of ``summary["model"]`` (docs/conventions.md: frame, links, signs).

    Attributes
    ----------
    a, c, m, I : tuple of 5 floats
        Link length (m), COM distance from the DISTAL joint O_i (m), mass (kg), centroidal
        moment of inertia about z (kg m^2), links 1..5 (shank, thigh, trunk, arm, forearm).
    h0 : float
        Height of the ankle O0 above the sole, m.
    a0f, a0b : float
        Sole length ahead of (toe) and behind (heel) the ankle, m.
    g : float
        Gravity along -y, m/s^2.
    """

    a: tuple[float, ...]
    c: tuple[float, ...]
    m: tuple[float, ...]
    I: tuple[float, ...]
    h0: float
    a0f: float
    a0b: float
    g: float

    @property
    def weight(self) -> float:
        """M g, N."""
        return float(sum(self.m) * self.g)


@dataclass(frozen=True)
class Law:
    """The contact law of the final stage, ``summary["contact"]`` (eqs. 3-4).

    kappa (N/m), f0 (N), xdot_hat (m/s) and mu (-).
    """

    kappa: float
    f0: float
    xdot_hat: float
    mu: float


@dataclass(frozen=True)
class Margins:
    """A margin set the run was planned with, ``summary["margins"]``.

    Attributes
    ----------
    name : str
    cop : {'paper', 'exact'}
        Which centre of pressure the margin keeps inside the sole: the paper's u_1 / fn0 or
        the exact x_p = (u_1 - h0 ft0) / fn0.
    cop_margin : float
        Distance kept from the heel and the toe, m.
    cop_load : float
        The centre of pressure is judged against cop_load fn0 (1: the load itself): inside
        the sole even if the foot carried only that fraction of its load.
    friction : float
        Fraction of mu allowed to the foot: |ft0| <= friction mu fn0.
    fn_min : float
        Smallest foot normal force, N.
    clearance : float
        Height kept by the contact points outside F, m.
    approach_speed, approach_height : float
        The points of F come down at most approach_speed (1 + y / approach_height) m/s
        (0: no such limit), m/s and m.
    torque : float
        Fraction of the torque limits the plan may use (intervals 1..N-1).
    contact_friction : float
        Fraction of mu the points of F may use: |ft_i| <= contact_friction mu fn_i
        (1: no such limit).
    contact_friction_floor : float
        N: the bound is contact_friction mu fn_i + (1 - contact_friction) mu floor.
    N : float
        The margin set's own grid (0: the task's); information, not judged.
    goal_box : float
        rad: the plan's final pose within this of q_goal (0: goal_tol); the goal-box row
        judges goal_tol.
    rest_gap, rest_fn_min, rest_cop_margin : float
        m, N, m: how the set chose the run's start and goal poses (rest states on a rigid
        floor); information, the poses are the summary's.
    """

    name: str
    cop: str
    cop_margin: float
    friction: float
    fn_min: float
    clearance: float
    approach_speed: float = 0.0
    approach_height: float = 0.05
    torque: float = 1.0
    N: float = 0.0
    contact_friction: float = 1.0
    contact_friction_floor: float = 0.0
    goal_box: float = 0.0
    rest_gap: float = 0.0
    rest_fn_min: float = 0.0
    rest_cop_margin: float = 0.0
    cop_load: float = 1.0


PAPER = Margins(name="paper", cop="paper", cop_margin=0.0, friction=1.0, fn_min=0.0,
                clearance=0.0)
"""The paper's problem: no margins (what ``margins`` absent or null means)."""

_BODY_RANGES = {  # field: (low, high, low is strict, length or None)
    "a": (0.0, 5.0, True, NLINK), "c": (0.0, 5.0, False, NLINK), "m": (0.0, 1000.0, True, NLINK),
    "I": (0.0, 100.0, False, NLINK), "h0": (0.0, 0.5, True, None), "a0f": (0.0, 1.0, True, None),
    "a0b": (0.0, 1.0, True, None), "g": (0.0, 100.0, False, None),
}
_LAW_RANGES = {"kappa": (0.0, 1e9, True, None), "f0": (0.0, 1e6, True, None),
               "xdot_hat": (0.0, 100.0, True, None), "mu": (0.0, 10.0, False, None)}
_MARGIN_RANGES = {"cop_margin": (0.0, 0.5, False, None), "friction": (0.0, 1.0, True, None),
                  "fn_min": (0.0, 1e5, False, None), "clearance": (0.0, 1.0, False, None),
                  "approach_speed": (0.0, 100.0, False, None),
                  "approach_height": (0.0, 10.0, True, None), "torque": (0.0, 1.0, True, None),
                  "N": (0.0, 1e6, False, None), "contact_friction": (0.0, 1.0, True, None),
                  "contact_friction_floor": (0.0, 1e5, False, None),
                  "goal_box": (0.0, 10.0, False, None), "rest_gap": (0.0, 1.0, False, None),
                  "rest_fn_min": (0.0, 1e5, False, None),
                  "rest_cop_margin": (0.0, 0.5, False, None),
                  "cop_load": (0.0, 1.0, True, None)}
_MARGIN_DEFAULTS = {"approach_speed": 0.0, "approach_height": 0.05, "torque": 1.0, "N": 0.0,
                    "contact_friction": 1.0, "contact_friction_floor": 0.0, "goal_box": 0.0,
                    "rest_gap": 0.0, "rest_fn_min": 0.0, "rest_cop_margin": 0.0,
                    "cop_load": 1.0}
"""Margin fields a set may leave out (no landing-speed limit, the full torque limits)."""


def number(where: str, value: Any, lo: float | None = None, hi: float | None = None,
           strict_lo: bool = False) -> float:
    """A finite number in [lo, hi] (or (lo, hi] with ``strict_lo``), else :class:`SummaryError`.

    ``where`` names the field in the message (e.g. ``"model.h0"``).

    Parameters
    ----------
    where : str
        The field, for the message.
    value : Any
        The value read from summary.json; a bool is refused.
    lo, hi : float, optional
        Bounds; None: unbounded on that side.
    strict_lo : bool
        Exclude ``lo`` itself.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SummaryError(f"summary.json: {where}: expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise SummaryError(f"summary.json: {where}: must be finite, got {value!r}")
    low = lo is not None and (value <= lo if strict_lo else value < lo)
    if low or (hi is not None and value > hi):
        left = "(" if strict_lo else "["
        lo_s, hi_s = ("-inf" if lo is None else f"{lo:g}"), ("inf" if hi is None else f"{hi:g}")
        raise SummaryError(f"summary.json: {where}: {value:g} is outside the allowed range "
                           f"{left}{lo_s}, {hi_s}]")
    return value


def numbers(where: str, value: Any, length: int, lo: float | None = None,
            hi: float | None = None, strict_lo: bool = False) -> tuple[float, ...]:
    """A list of ``length`` numbers, each as :func:`number`.

    Parameters
    ----------
    where : str
        The field, for the message (entry i is named ``where[i]``).
    value : Any
        The value read from summary.json: a list or tuple.
    length : int
        The required number of entries.
    lo, hi : float, optional
        Bounds of every entry; None: unbounded on that side.
    strict_lo : bool
        Exclude ``lo`` itself.
    """
    if not isinstance(value, (list, tuple)) or len(value) != length:
        raise SummaryError(f"summary.json: {where}: expected a list of {length} numbers, "
                           f"got {value!r}")
    return tuple(number(f"{where}[{i}]", v, lo, hi, strict_lo) for i, v in enumerate(value))


def _table(section: str, value: Any, ranges: dict) -> dict[str, Any]:
    """The fields of a table with exactly the keys of ``ranges``, each range-checked."""
    if not isinstance(value, dict):
        raise SummaryError(f"summary.json: {section}: expected an object, got {value!r}")
    for key in value:
        if key not in ranges:
            raise SummaryError(f"summary.json: {section}.{key}: unknown field "
                               f"(known: {', '.join(ranges)})")
    out = {}
    for key, (lo, hi, strict, length) in ranges.items():
        if key not in value:
            raise SummaryError(f"summary.json: {section}.{key}: missing")
        where = f"{section}.{key}"
        out[key] = (numbers(where, value[key], length, lo, hi, strict) if length
                    else number(where, value[key], lo, hi, strict))
    return out


def read_body(value: Any) -> Body:
    """:class:`Body` of ``summary["model"]``; each COM must lie on its link (c_i <= a_i)."""
    body = Body(**_table("model", value, _BODY_RANGES))
    for i, (ai, ci) in enumerate(zip(body.a, body.c)):
        if ci > ai:
            raise SummaryError(f"summary.json: model.c[{i}]: {ci:g} m exceeds the link length "
                               f"a[{i}] = {ai:g} m")
    return body


def read_law(value: Any) -> Law:
    """:class:`Law` of ``summary["contact"]``."""
    return Law(**_table("contact", value, _LAW_RANGES))


def read_margins(value: Any) -> Margins | None:
    """:class:`Margins` of ``summary["margins"]``, or None when it is absent or null."""
    if value is None:
        return None
    if not isinstance(value, dict):
        raise SummaryError(f"summary.json: margins: expected an object or null, got {value!r}")
    rest = {**_MARGIN_DEFAULTS, **{k: v for k, v in value.items() if k not in ("name", "cop")}}
    fields = _table("margins", rest, _MARGIN_RANGES)
    name, cop = value.get("name"), value.get("cop")
    if not isinstance(name, str):
        raise SummaryError(f"summary.json: margins.name: expected a string, got {name!r}")
    if cop not in ("paper", "exact"):
        raise SummaryError(f"summary.json: margins.cop: expected 'paper' or 'exact', "
                           f"got {cop!r}")
    return Margins(name=name, cop=cop, **fields)
