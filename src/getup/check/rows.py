"""The physics rows of ``getup check``: dynamics, contact law, foot and non-penetration.

Each row is re-derived from the run folder with code of its own: the midpoint states from
the node arrays (docs/conventions.md: Transcription), the rigid-body dynamics and
contact-point kinematics from Pinocchio (:mod:`.body`), the contact law from the formula of
docs/conventions.md (:mod:`.contact_law`), the foot rows from Pinocchio's joint-1 force.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from getup.check.body import Evaluation, PinocchioBody
from getup.check.contact_law import normal_force, tangential_force
from getup.check.summary import NLINK, PAPER, Body, Law, Margins

Row = tuple[str, float, str, bool, str]
"""(name, worst, unit, info, detail) of one row, before its tolerance is attached."""


@dataclass(frozen=True)
class Midpoints:
    """The state of interval k at its midpoint (docs/conventions.md: Transcription), k = 0..N-1.

    Attributes
    ----------
    q, qd : ndarray (N, 5)
        qbar = (q_k + q_(k+1)) / 2 (rad) and qdbar (rad/s).
    qdd : ndarray (N, 5)
        (qd_(k+1) - qd_k) / h, rad/s^2.
    kin : ndarray (N, 5)
        The kinematic defect (6a) q_(k+1) - q_k - h qdbar, rad.
    """

    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    kin: np.ndarray

    @classmethod
    def of(cls, q: np.ndarray, qd: np.ndarray, h: float) -> Midpoints:
        """From the node arrays q, qd (N+1, 5) and the interval h (s).

        Parameters
        ----------
        q : ndarray, shape (N+1, 5)
            Joint angles at the nodes, rad.
        qd : ndarray, shape (N+1, 5)
            Joint rates at the nodes, rad/s.
        h : float
            Interval length, s.
        """
        qb, qdb = 0.5 * (q[1:] + q[:-1]), 0.5 * (qd[1:] + qd[:-1])
        return cls(q=qb, qd=qdb, qdd=(qd[1:] - qd[:-1]) / h, kin=q[1:] - q[:-1] - h * qdb)


def dynamics_rows(ev: Evaluation, u: np.ndarray, foot: np.ndarray, mid: Midpoints,
                  dynamic: bool) -> list[Row]:
    """(6a), (6b) or the pseudo-static row, and the stored foot reaction.

    Parameters
    ----------
    ev : Evaluation
        Pinocchio at the N midpoints, with the stored contact forces.
    u : ndarray (N, 5)
        Stored torques, N m.
    foot : ndarray (N, 3)
        Stored [ft0, fn0, u_1 / fn0].
    mid : Midpoints
    dynamic : bool
        The final stage's model: full dynamics (6b) or pseudo-static (8).

    Returns
    -------
    list of Row
    """
    name = "dynamic defect (6b)" if dynamic else "pseudo-static"
    return [("kinematic defect (6a)", float(np.abs(mid.kin).max()), "rad", False, ""),
            (name, float(np.abs(ev.tau - u).max()), "N m", False, ""),
            ("foot reaction", float(np.abs(ev.reaction - foot[:, :2]).max()), "N", False, "")]


def contact_rows(ev: Evaluation, fc: np.ndarray, law: Law, active: tuple[int, ...],
                 margins: Margins | None) -> list[Row]:
    """The contact law at the points of F, zero forces outside F, and non-penetration.

    Parameters
    ----------
    ev : Evaluation
        Heights ``points[:, 1:, 1]`` and horizontal velocities ``velocity[:, :, 0]`` of
        O1..O5 at the midpoints.
    fc : ndarray (N, 5, 2)
        Stored [ft, fn] at O1..O5, N.
    law : Law
    active : tuple of int
        The set F (1-based).
    margins : Margins or None
        With margins, the points outside F must stay ``clearance`` above the ground (on
        intervals 1..N-1, like every margin row; interval 0 is judged by the paper's rows).

    Returns
    -------
    list of Row
    """
    y, xdot = ev.points[:, 1:, 1], ev.velocity[:, :, 0]
    inside = [i - 1 for i in active]
    outside = [i for i in range(NLINK) if i not in inside]
    fn, ft = normal_force(y[:, inside], law), tangential_force(y[:, inside], xdot[:, inside], law)
    law_err = max(np.abs(fc[:, inside, 1] - fn).max(initial=0.0),
                  np.abs(fc[:, inside, 0] - ft).max(initial=0.0),
                  np.abs(fc[:, outside, :]).max(initial=0.0))
    clearance = (margins or PAPER).clearance
    low = float(y[:, outside].min(initial=np.inf))
    detail = f"lowest {low:.4f} m" if outside else "no point outside F"
    if margins is not None:
        detail += f", clearance {clearance:g} m ({margins.name})"
    held = _margin_intervals(len(y), margins)
    below = float((np.where(held, clearance, 0.0)[:, None] - y[:, outside]).max(initial=-np.inf))
    rows = [("contact law", float(law_err), "N", False, ""),
            ("non-penetration", max(below, 0.0) if outside else 0.0, "m", False, detail)]
    if margins is not None and margins.approach_speed > 0:  # soft landings of the points in F
        v, band = margins.approach_speed, margins.approach_height
        ydot = ev.velocity[:, :, 1]
        excess = -(ydot[held][:, inside] + v * (1.0 + y[held][:, inside] / band))
        rows.append(("approach speed", max(float(excess.max(initial=0.0)), 0.0), "m/s", False,
                     f"points of F come down at most {v:g} (1 + y / {band:g}) m/s "
                     f"({margins.name})"))
    if margins is not None and margins.contact_friction < 1.0:  # no saturated sliding in F
        s, floor = margins.contact_friction, margins.contact_friction_floor
        f = fc[held][:, inside]
        excess = np.abs(f[..., 0]) - law.mu * (s * f[..., 1] + (1 - s) * floor)
        rows.append(("contact friction", max(float(excess.max(initial=0.0)), 0.0), "N", False,
                     f"|ft_i| <= mu ({s:g} fn_i + {1 - s:g} x {floor:g} N) in F "
                     f"({margins.name})"))
    return rows


HOVER_HEIGHT = 0.001
"""m: a point of F higher than this above the ground is off a rigid floor."""


def hover_rows(ev: Evaluation, fc: np.ndarray, body: Body, active: tuple[int, ...]) -> list[Row]:
    """The force the plan carries at points of F more than :data:`HOVER_HEIGHT` above the
    ground (information): the penalty law's force at a distance, which a rigid floor does
    not give (the law's 35 N at 6 mm), as a fraction of the body's weight M g.

    Parameters
    ----------
    ev : Evaluation
        Heights ``points[:, 1:, 1]`` of O1..O5 at the midpoints, m.
    fc : ndarray (N, 5, 2)
        Stored [ft, fn] at O1..O5, N.
    body : Body
        Uses m (kg) and g (m/s^2).
    active : tuple of int
        The set F (1-based).

    Returns
    -------
    list of Row
        One row: the largest sum over the points of F above HOVER_HEIGHT of fn_i, over the
        intervals, / (M g).
    """
    weight = float(np.sum(body.m)) * body.g
    inside = [i - 1 for i in active]
    y, fn = ev.points[:, 1:, 1][:, inside], fc[:, inside, 1]
    off = np.where(y > HOVER_HEIGHT, fn, 0.0)
    total = off.sum(axis=1)
    k = int(np.argmax(total)) if total.size else 0
    worst = float(total[k]) if total.size else 0.0
    detail = "no point of F" if not inside else (
        f"{worst:.1f} N on interval {k}" + (
            f" in all, most at point {inside[int(np.argmax(off[k]))] + 1}, "
            f"{1e3 * y[k, int(np.argmax(off[k]))]:.1f} mm up" if worst > 0 else "")
        + f", mean {total.mean() / weight:.3f} M g")
    return [("force off the ground", worst / weight if weight > 0 else 0.0, "M g", True,
             detail)]


def _margin_intervals(n: int, margins: Margins | None) -> np.ndarray:
    """Where a margin set's rows hold: intervals 1..N-1 (bool (N,)). Interval 0 has the start
    pose's holding torques, fixed, so it is judged by the paper's rows (as it is planned)."""
    held = np.ones(n, dtype=bool)
    if margins is not None:
        held[0] = False
    return held


def foot_rows(reaction: np.ndarray, u1: np.ndarray, body: Body, law: Law,
              margins: Margins | None) -> list[Row]:
    """Friction cone (5b), the foot's normal force (5a), and both centres of pressure.

    The paper's (5c) bounds u_1 / fn0; the exact centre of pressure of the massless foot is
    x_p = (u_1 - h0 ft0) / fn0 (docs/conventions.md). Both rows are multiplied out by fn0
    (N m). Without margins (the paper's problem) (5c) is judged and x_p is information only;
    a margin set judges the one its ``cop`` names, ``cop_margin`` inside the sole, and
    reports the other. Margins hold on intervals 1..N-1; interval 0 (its torques fixed to
    the start pose's) is judged by the paper's rows, as the planner leaves it.

    Parameters
    ----------
    reaction : ndarray (N, 2)
        (ft0, fn0) from Pinocchio, N.
    u1 : ndarray (N,)
        Stored ankle torque, N m.
    body : Body
        Uses a0f, a0b, h0.
    law : Law
        Uses mu, the foot's friction coefficient.
    margins : Margins or None

    Returns
    -------
    list of Row
    """
    ft0, fn0 = reaction[:, 0], reaction[:, 1]
    m = margins or PAPER
    named = f" ({margins.name})" if margins is not None else ""
    held = _margin_intervals(len(fn0), margins)
    frac, fn_min = np.where(held, m.friction, 1.0), np.where(held, m.fn_min, 0.0)
    friction = float(np.max(np.abs(ft0) - frac * law.mu * fn0))
    rows = [("friction cone", friction, "N", False,
             f"|ft0| <= {m.friction:g} mu fn0{named}" if margins is not None else ""),
            ("foot normal force (5a)", float(np.max(fn_min - fn0)), "N", False,
             f"min fn0 {fn0.min():.1f} N" + (f" >= {m.fn_min:g} N{named}" if margins else ""))]
    inset = np.where(held, m.cop_margin, 0.0)
    toe, heel = body.a0f - inset, body.a0b - inset
    load = np.where(held, m.cop_load, 1.0) * fn0  # inside even at cop_load of the load
    for name, moment, kind in (("centre of pressure", u1, "paper"),
                               ("exact centre of pressure", u1 - body.h0 * ft0, "exact")):
        worst = float(max(np.max(moment - toe * load), np.max(-heel * load - moment)))
        loaded = fn0 > 0
        x = moment[loaded] / fn0[loaded]
        where = "u_1/fn0" if kind == "paper" else "x_p"
        detail = (f"{where} in [{x.min():+.4f}, {x.max():+.4f}] m, sole [{-body.a0b:+.3f}, "
                  f"{body.a0f:+.3f}] m" if x.size else "fn0 <= 0 everywhere")
        if margins is not None and kind == m.cop:
            detail += f", margin {m.cop_margin:g} m{named}"
            if m.cop_load < 1.0:
                detail += f" at {m.cop_load:g} fn0"
        rows.append((name, worst, "N m", kind != m.cop, detail))
    return rows


def physics_rows(body: Body, law: Law, margins: Margins | None, traj: dict[str, np.ndarray],
                 h: float, active: tuple[int, ...], dynamic: bool) -> list[Row]:
    """Every physics row of a run (see :func:`dynamics_rows`, :func:`contact_rows`,
    :func:`foot_rows`) plus the stored positions P against forward kinematics.

    Parameters
    ----------
    body, law, margins
        From ``summary.json``.
    traj : dict of str to ndarray
        ``trajectory.npz`` (the run folder's shapes and units).
    h : float
        Interval length T / N, s.
    active : tuple of int
        The set F.
    dynamic : bool
        The final stage's model is the full dynamics (else pseudo-static).

    Returns
    -------
    list of Row
    """
    pb = PinocchioBody(body)
    mid = Midpoints.of(traj["q"], traj["qd"], h)
    ev = pb.evaluate(mid.q, mid.qd, mid.qdd if dynamic else None, traj["fc"])
    rows = dynamics_rows(ev, traj["u"], traj["foot"], mid, dynamic)
    rows += contact_rows(ev, traj["fc"], law, active, margins)
    rows += foot_rows(ev.reaction, traj["u"][:, 0], body, law, margins)
    rows += hover_rows(ev, traj["fc"], body, active)
    P = pb.positions(traj["q"])
    rows.append(("joint positions P", float(np.abs(P - traj["P"]).max()), "m", False, ""))
    return rows
