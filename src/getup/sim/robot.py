"""The ``robot`` controller: a robot's sensors, gains free of the contact law, the ankle
torque limited by the measured load.

It reads what a robot has: joint encoders (q_1 the ankle's encoder, the shank's angle from
the foot; the rates their estimate) and the ankle's force-torque sensor, the foot's force
(ft, fn) on the shank. It does not assume the foot is welded (the ankle torque is what the
measured load lets the sole carry) nor that the plan's load share is true (the plan's
contact forces enter only through its torques, the feed-forward).

- **Gains** (:class:`RobotSettings`): a time-varying LQR on the step linearised along the
  reference under a fixed contact law of the controller's own, kappa = 1e4 N/m and
  f0 = 20 N at every point (the plan's law has kappa = 1e5 and f0 = 200 N): a loaded point
  is a spring of about 1e4 N/m to the gains, so they do not drive a limb into the floor
  nor count on the floor to hold it, and a point in the air carries nothing. The gains
  depend on the body, this law and the weights only, never on the plan's penalty
  stiffness (``kappa = 0``: no contact at all, :data:`NO_CONTACT`). The state weight adds
  the capture point's error where the foot carries the body under that law (as ``tvlqr``
  does under the plan's). The rates pass a first-order low-pass (``rate_filter``, 10 ms):
  a robot's differenced encoders are noisy, and 0.02 rad/s of rate noise through the
  unfiltered rate gains rocks the light foot within 0.05 s. With the weights q 1e3,
  qd 10, u 0.1, capture 1e6 the largest gains on the robust and hard-floor plans are
  3.7e3-6.0e3 N m/rad and 1.2e3-1.3e3 N m s/rad, whatever the plan's kappa.
- **Integral term**: u_I,k+1 = u_I,k - k_I dt (q - q_ref), each joint's within
  +-``integral_max``: the torque the plan's load share got wrong (a lying pose on a hard
  floor carries its loads elsewhere than the plan's sinking supports) is learnt, not
  assumed.
- **Ankle limit**: with the measured (ft, fn) (fn floored at 0, |ft| at ``friction`` fn),
  the torque u_1 the sole can carry with its centre of pressure ``cop_margin`` inside the
  heel and toe is  -(a0b - m) fn + h0 ft <= u_1 <= (a0f - m) fn + h0 ft  (the ``qp`` controller's
  centre-of-pressure rows, :mod:`getup.sim.foot_qp`). Below ``fn_on`` the interval is
  also scaled by fn / fn_on, so an unloading sole gets no ankle torque (a free, light foot
  is not spun).
- **Preflight**: before the first torque, the measured load and the centre of pressure
  of the planned first ankle torque, x_p = (u_1 - h0 ft) / fn, are compared with the
  plan's (:meth:`RobotController.preflight`); the summary's ``controller.preflight`` says
  whether they agree (load within ``load_tol`` of the plan's, x_p inside the sole by the
  margin).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import numpy as np

from getup.sim.controllers import Controller, capture_rows
from getup.sim.lqr import riccati
from getup.sim.plant import NX, Param

NO_CONTACT = 1.0e-6
"""kappa (N/m) and f0 (N) of a contact-free gains' model (``RobotSettings.kappa`` 0): a
point carries under 1e-6 N at any height the plan reaches."""


@dataclass(frozen=True)
class RobotSettings:
    """Weights and foot limits of the ``robot`` controller.

    Attributes
    ----------
    q : float
        LQR weight of a joint-angle error per step, 1/rad^2.
    qd : float
        LQR weight of a joint-rate error per step, s^2/rad^2.
    u : float
        LQR weight of a torque per step, 1/(N m)^2.
    kappa : float
        Stiffness of the gains' contact law, N/m (0: no contact forces in the gains' model).
        1e4: on the hard-floor plans 2e4 keeps 6 more of 100 MuJoCo samples on T4 but 29
        and 18 fewer on T2 and T3 under noise and one period of delay (docs/mujoco.md).
    f0 : float
        Force at zero gap of the gains' contact law, N (0 with ``kappa`` 0).
    capture : float
        Weight of the capture point's error, 1/m^2, scaled by the share of the weight the
        foot carries under the gains' own law, (fn0 / M g)^2 (as :class:`getup.sim.lqr.LqrWeights`
        does under the plan's law; 0: off).
    rate_filter : float
        Time constant of the first-order low-pass on the measured joint rates, s (0: none).
    integral : float
        Integral gain on the joint-angle errors, N m / (rad s) (0: none): the torque the
        plan's load share got wrong, learnt (each joint's term within +-``integral_max``).
    integral_max : float
        Bound of each joint's integral torque, N m.
    cop_margin : float
        m, m: the centre of pressure kept this far inside the heel and the toe.
    friction : float
        |ft| is taken at most ``friction`` fn in the ankle limit (the sensor's ft beyond it
        would be a sliding sole, whose torque the limit does not trust).
    fn_on : float
        N: below this measured load the ankle interval shrinks as fn / fn_on (0 at 0).
    load_tol : float
        Preflight: the measured load may differ from the plan's by this fraction of the
        body's weight.
    """

    q: float = 1.0e3
    qd: float = 10.0
    u: float = 0.1
    kappa: float = 1.0e4
    f0: float = 20.0
    capture: float = 1.0e6
    rate_filter: float = 0.01
    integral: float = 300.0
    integral_max: float = 30.0
    cop_margin: float = 0.01
    friction: float = 0.8
    fn_on: float = 50.0
    load_tol: float = 0.15


def ankle_limits(fn: float, ft: float, a0f: float, a0b: float, h0: float,
                 settings: RobotSettings = RobotSettings()) -> tuple[float, float]:
    """The ankle torques the measured load lets the sole carry (module docstring).

    Parameters
    ----------
    fn, ft : float
        The ankle sensor's normal and tangential force (the foot's force on the shank), N.
    a0f, a0b, h0 : float
        Toe and heel distance from the ankle's vertical, ankle height, m.
    settings : RobotSettings

    Returns
    -------
    lo, hi : float
        The bounds of u_1, N m (both 0 when fn <= 0).
    """
    s = settings
    fn = max(float(fn), 0.0)
    ft = float(np.clip(ft, -s.friction * fn, s.friction * fn))
    lo = -(a0b - s.cop_margin) * fn + h0 * ft
    hi = (a0f - s.cop_margin) * fn + h0 * ft
    fade = min(fn / s.fn_on, 1.0) if s.fn_on > 0 else 1.0
    return lo * fade, hi * fade


class RobotController(Controller):
    """Feed-forward, an LQR on the controller's own contact law (filtered rates) and a
    bounded integral term; the ankle limited by the measured load (module docstring).

    Parameters
    ----------
    ref, model_plant, times, u_max
        As for :class:`getup.sim.controllers.Controller`.
    robot_settings : RobotSettings
        Its weights and foot limits (``robot_settings=`` of the simulation functions).
    cache : dict, optional
        Gains shared between simulations of the same reference (a Monte Carlo).
    """

    kind = "robot"

    def __init__(self, ref, model_plant, times, u_max,
                 robot_settings: RobotSettings = RobotSettings(),
                 cache: dict | None = None) -> None:
        super().__init__(ref, model_plant, times, u_max)
        t0 = time.perf_counter()
        self.settings = settings = robot_settings
        self.model = model_plant.model
        self.ankle_clipped = 0
        self.rates: np.ndarray | None = None
        self.u_int = np.zeros(5)
        self.preflight_report: dict | None = None
        key = ("robot", settings.q, settings.qd, settings.u, settings.kappa, settings.f0,
               settings.capture, len(times), model_plant.dt)
        if cache is not None and key in cache:
            self.K = cache[key]
        else:
            self.K = self.gains(model_plant)
            if cache is not None:
                cache[key] = self.K
        self.wall["setup"] = time.perf_counter() - t0

    def gains(self, model_plant) -> np.ndarray:
        """K (M, 5, 10) of the LQR on the step along the reference under the gains' own
        law (``kappa``, ``f0``; contact-free when 0), with the capture-point weight."""
        s = self.settings
        p = model_plant.p[:Param.DT].copy()
        p[Param.KAPPA] = s.kappa or NO_CONTACT
        p[Param.F0] = s.f0 or NO_CONTACT
        M = len(self.times)
        A, B = np.zeros((M, NX, NX)), np.zeros((M, NX, 5))
        fn0 = np.zeros(M)
        z = model_plant.guess()
        for k in range(M):
            st, A[k], B[k], _, _ = model_plant.linearise(self.x_ref[k], self.u_ff[k], z, p)
            z, fn0[k] = st.z, st.reaction[1]
        Q = np.diag([s.q] * 5 + [s.qd] * 5)
        Qk = Q
        if s.capture:
            share = np.clip(fn0 / self.model.weight, 0.0, 1.0)[:, None]
            c = capture_rows(self.model, self.x_ref) * share
            Qk = Q + s.capture * np.einsum("ki,kj->kij", c, c)
        K, _ = riccati(A, B, Qk, s.u * np.eye(5), Q)
        return K

    def params(self) -> dict:
        """The summary's ``controller`` entry: kind, settings, period, largest gains,
        preflight and how often the ankle limit acted."""
        return {"kind": self.kind, "settings": asdict(self.settings),
                "period": float(self.nominal.dt),
                "gain_max": {"angle": float(np.max(np.abs(self.K[:, :, :5]))),
                             "rate": float(np.max(np.abs(self.K[:, :, 5:])))},
                "sensors_used": ["joint encoders (q_1 the ankle's)", "ankle force sensor"],
                "preflight": self.preflight_report,
                "ankle_clipped": int(self.ankle_clipped)}

    def preflight(self, measured: np.ndarray | None) -> dict:
        """Check the measured load and centre of pressure against the plan's first torque.

        Parameters
        ----------
        measured : ndarray (2,) or None
            The ankle sensor's (ft, fn) at rest before t = 0, N.

        Returns
        -------
        dict
            ``ok``, the measured and planned load (N), the centre of pressure of the
            planned first ankle torque under the measured load (m, None without load) and
            ``detail`` (what disagrees).
        """
        m, s = self.model, self.settings
        weight = m.weight
        st = self.nominal.step(self.x_ref[0], self.u_ff[0], self.nominal.guess())
        fn_plan = float(st.reaction[1])
        if measured is None:
            rep = {"ok": False, "fn_measured": None, "fn_plan": fn_plan, "cop": None,
                   "detail": "no force measurement before the first torque"}
        else:
            ft, fn = (float(v) for v in measured)
            cop = (self.u_ff[0, 0] - m.h0 * ft) / fn if fn > 1.0 else None
            why = []
            if abs(fn - fn_plan) > s.load_tol * weight:
                why.append(f"the foot carries {fn:.1f} N against the plan's {fn_plan:.1f} N")
            lo, hi = -m.a0b + s.cop_margin, m.a0f - s.cop_margin
            if cop is None:
                why.append(f"the sole is unloaded ({fn:.1f} N) where the plan's first ankle "
                           f"torque {self.u_ff[0, 0]:.1f} N m needs a load")
            elif not lo <= cop <= hi:
                why.append(f"the first ankle torque needs its centre of pressure at "
                           f"{cop:+.3f} m, outside [{lo:+.3f}, {hi:+.3f}] m")
            rep = {"ok": not why, "fn_measured": fn, "fn_plan": fn_plan, "cop": cop,
                   "detail": "; ".join(why) or "load and centre of pressure as planned"}
        self.preflight_report = rep
        return rep

    def filtered(self, x: np.ndarray) -> np.ndarray:
        """The state with its rates through the low-pass of ``rate_filter`` (the first
        measurement starts it)."""
        tau, dt = self.settings.rate_filter, self.nominal.dt
        if self.rates is None or tau <= 0:
            self.rates = x[5:].copy()
        else:
            self.rates = self.rates + dt / (tau + dt) * (x[5:] - self.rates)
        return np.r_[x[:5], self.rates]

    def __call__(self, k: int, x: np.ndarray, measured: np.ndarray | None) -> np.ndarray:
        """Torque (5,) of period k: u_ff,k + u_I - K_k (x_f - x_ref,k) (x_f: the rates
        low-passed), u_1 within the measured load's limits (:func:`ankle_limits`), clipped.
        Without a measurement (getup's engine at k = 0) u_1 is not limited and the
        preflight waits for the first one."""
        x = self.filtered(x)
        s = self.settings
        if s.integral:
            self.u_int = np.clip(self.u_int - s.integral * self.nominal.dt
                                 * (x[:5] - self.x_ref[k, :5]), -s.integral_max, s.integral_max)
        u = self.u_ff[k] + self.u_int - self.K[k] @ (x - self.x_ref[k])
        m = self.model
        if measured is None:
            return self.clip(u)
        if self.preflight_report is None:
            self.preflight(measured)
        lo, hi = ankle_limits(measured[1], measured[0], m.a0f, m.a0b, m.h0, s)
        if not lo <= u[0] <= hi:
            self.ankle_clipped += 1
            u[0] = min(max(u[0], lo), hi)
        return self.clip(u)
