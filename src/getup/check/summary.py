"""What the checker reads from ``summary.json``: the body, the law and the margins as records.

Every field is checked by the run-folder reader (:mod:`getup.io.run_fields`, which every
reader shares, the planner's code out of the loop): a tampered or foreign summary is
refused with a :class:`SummaryError` that names the field.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from getup.io.names import NLINK
from getup.io.run_fields import (
    LAW_RANGES,
    SummaryError,
    body_fields,
    margin_fields,
    number,
    numbers,
    table,
)

__all__ = ["NLINK", "PAPER", "Body", "Law", "Margins", "SummaryError", "number", "numbers",
           "read_body", "read_law", "read_margins"]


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

def read_body(value: Any) -> Body:
    """:class:`Body` of ``summary["model"]``; each COM must lie on its link (c_i <= a_i)."""
    return Body(**body_fields(value))


def read_law(value: Any) -> Law:
    """:class:`Law` of ``summary["contact"]``."""
    return Law(**table("contact", value, LAW_RANGES))


def read_margins(value: Any) -> Margins | None:
    """:class:`Margins` of ``summary["margins"]``, or None when it is absent or null."""
    fields = margin_fields(value)
    return None if fields is None else Margins(**fields)
