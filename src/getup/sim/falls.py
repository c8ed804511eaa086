"""Foot events: when does the welded foot of the simulation fall?

The plant's foot cannot move, so a fall is judged from the reaction the ground would have
to give it (docs/conventions.md, Simulation). On each step, with (ft0, fn0) the foot reaction and
x_p = (u_1 - h0 ft0) / fn0 the exact centre of pressure:

- ``lift``: fn0 <= 0 (the ground would have to pull);
- ``slip``: |ft0| > (1 + RATIO_TOL) mu fn0;
- ``tip``: x_p > a0f + COP_TOL or x_p < -a0b - COP_TOL;

a condition that holds on every step for DWELL seconds is a fall, dated at the first step
of that stretch. A lift is judged before the others (x_p and the ratio are meaningless
there). ``diverged`` (:func:`diverged`) is the state blowing up: a non-finite value, the
Newton solve of a step not converging, or a joint rate above RATE_MAX. :class:`Ending` is
the one judge of both, step by step, that every engine's loop asks whether to go on.
"""

from __future__ import annotations

import numpy as np

RATIO_TOL = 0.05
"""Friction ratio |ft0| / (mu fn0) allowed above 1, -. 5 %: the tanh law reaches mu only
asymptotically, so a real slip is far above it, while integration noise is far below."""
COP_TOL = 0.005
"""Distance the centre of pressure may pass the sole's edge, m (5 mm: the sole's rubber)."""
DWELL = 0.020
"""How long a condition must hold to count as a fall, s (20 ms: 8 steps of 2.5 ms; shorter
excursions are impact transients a compliant sole absorbs)."""
RATE_MAX = 50.0
"""Joint rate beyond which the state counts as diverged, rad/s (2.5 times the trajectory's
bound qd_max = 20 rad/s)."""
RES_MAX = 1e-6
"""Newton residual beyond which a step counts as not converged, N m."""


def centre_of_pressure(u1: np.ndarray, ft0: np.ndarray, fn0: np.ndarray, h0: float) -> np.ndarray:
    """Exact centre of pressure x_p = (u_1 - h0 ft0) / fn0, m (nan where fn0 <= 0).

    Parameters
    ----------
    u1 : array_like
        Ankle torque, N m.
    ft0, fn0 : array_like
        Tangential and normal foot reaction, N (same shape as ``u1``).
    h0 : float
        Ankle height above the sole, m.

    Returns
    -------
    ndarray
        x_p, m, in the foot frame (positive towards the toe), the shape of ``u1``.
    """
    u1, ft0, fn0 = (np.asarray(v, dtype=float) for v in (u1, ft0, fn0))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(fn0 > 0.0, (u1 - h0 * ft0) / fn0, np.nan)


def violation(ft0: float, fn0: float, xp: float, mu: float, a0f: float, a0b: float
              ) -> tuple[str, str] | None:
    """The foot condition a single step violates: (kind, detail) or None.

    Parameters
    ----------
    ft0, fn0 : float
        Foot reaction, N.
    xp : float
        Exact centre of pressure, m (:func:`centre_of_pressure`).
    mu : float
        The plant's friction coefficient.
    a0f, a0b : float
        Sole length ahead of and behind the ankle, m.

    Returns
    -------
    tuple of (str, str) or None
        ('lift' | 'slip' | 'tip', a readable detail), beyond the tolerances
        ``RATIO_TOL`` and ``COP_TOL``; None when the step holds.
    """
    if not fn0 > 0.0:
        return "lift", f"fn0 = {fn0:.1f} N"
    if abs(ft0) > (1.0 + RATIO_TOL) * mu * fn0:
        return "slip", f"|ft0| / fn0 = {abs(ft0) / fn0:.3f} > mu = {mu:g}"
    if xp > a0f + COP_TOL:
        return "tip", f"x_p = {xp:+.4f} m past the toe ({a0f:g} m)"
    if xp < -a0b - COP_TOL:
        return "tip", f"x_p = {xp:+.4f} m past the heel ({-a0b:g} m)"
    return None


class FootMonitor:
    """Streaming fall detector: feed it every step, it says when the foot has fallen.

    Parameters
    ----------
    mu : float
        The plant's friction coefficient.
    a0f, a0b : float
        Sole extents ahead of and behind the ankle, m.
    dt : float
        Step, s.
    dwell : float
        See :data:`DWELL`.
    """

    def __init__(self, mu: float, a0f: float, a0b: float, dt: float,
                 dwell: float = DWELL) -> None:
        self.mu, self.a0f, self.a0b, self.dt = mu, a0f, a0b, dt
        self.need = max(1, round(dwell / dt))
        self.kind: str | None = None
        self.count = 0
        self.start_t = 0.0
        self.detail = ""

    def update(self, t: float, ft0: float, fn0: float, xp: float) -> dict | None:
        """Feed the step starting at time t; returns the fall {t, kind, detail} once it happens.

        Parameters
        ----------
        t : float
            Start time of the step, s.
        ft0, fn0 : float
            Foot reaction on the step, N.
        xp : float
            Exact centre of pressure, m.

        Returns
        -------
        dict or None
            The fall once a violation of one kind has lasted the dwell time; else None.
        """
        v = violation(ft0, fn0, xp, self.mu, self.a0f, self.a0b)
        if v is None:
            self.kind, self.count = None, 0
            return None
        kind, detail = v
        if kind != self.kind:
            self.kind, self.count, self.start_t, self.detail = kind, 0, t, detail
        self.count += 1
        if self.count >= self.need:
            return {"t": float(self.start_t), "kind": kind,
                    "detail": f"{self.detail} at t = {self.start_t:.3f} s, for "
                              f"{self.count * self.dt * 1e3:.0f} ms"}
        return None


def diverged(x: np.ndarray, residual: float) -> str | None:
    """Why the state x (10,) after a step counts as diverged, or None.

    Parameters
    ----------
    x : ndarray, shape (10,)
        State [q (rad), qd (rad/s)].
    residual : float
        Newton residual of the step, N m.

    Returns
    -------
    str or None
        The reason: a non-finite state, a residual above :data:`RES_MAX` or a joint rate
        above :data:`RATE_MAX`.
    """
    if not np.all(np.isfinite(x)) or not np.isfinite(residual):
        return "non-finite state"
    if residual > RES_MAX:
        return f"Newton did not converge (residual {residual:.1e} N m)"
    rate = float(np.max(np.abs(x[5:])))
    if rate > RATE_MAX:
        return f"joint rate {rate:.0f} rad/s > {RATE_MAX:g}"
    return None


class Ending:
    """What ends a simulation: the state diverging, or (when asked) the foot falling.

    Each engine's loop calls it once a step, after the step; the first fall (a divergence
    or the ``monitor``'s foot event) is kept in :attr:`fall`.

    Parameters
    ----------
    monitor : object
        The foot's fall detector, with ``update(t, *foot) -> dict | None``
        (:class:`FootMonitor`, or MuJoCo's pose monitor).
    stop_on_fall : bool
        End the simulation at a foot fall (a divergence always ends it).

    Attributes
    ----------
    fall : dict or None
        {``t``, ``kind``, ``detail``} of the first fall, None while there is none.
    """

    def __init__(self, monitor, stop_on_fall: bool) -> None:
        self.monitor, self.stop_on_fall = monitor, stop_on_fall
        self.fall: dict | None = None

    def __call__(self, t: float, why: str | None, *foot) -> bool:
        """Judge the step that started at ``t``; True when the simulation ends with it.

        Parameters
        ----------
        t : float
            Start time of the step, s.
        why : str or None
            Why the state after the step counts as diverged (:func:`diverged`), or None.
        *foot
            The monitor's measurements of the step (after ``t``).

        Returns
        -------
        bool
            True at a divergence, or at the first foot fall when ``stop_on_fall``.
        """
        if why is not None:
            self.fall = self.fall or {"t": float(t), "kind": "diverged",
                                      "detail": f"{why} at t = {t:.3f} s"}
            return True
        if self.fall is None:
            self.fall = self.monitor.update(t, *foot)
            return self.fall is not None and self.stop_on_fall
        return False


def rules() -> dict:
    """The fall rules in force, for summary.json."""
    return {"ratio_tol": RATIO_TOL, "cop_tol": COP_TOL, "dwell": DWELL, "rate_max": RATE_MAX,
            "residual_max": RES_MAX}
