"""Contact compliance of the ``qp`` controller: a stiffness estimate and a reference shift.

The penalty law fn(y) = f0 log2(1 + 2^(-kappa y / f0)) depends on the height y of a point
only through kappa y. Under a contact stiffness s kappa (s unknown to the controller) a
point carries its planned force at the height y / s, not at the planned y; a joint tracker
that holds the planned angles holds the planned heights and so puts other loads on the
contacts, and hence on the foot (fn0 = M g - sum fn_i at rest). The parts:

- :class:`StiffnessFilter`: a Kalman filter on theta = log s and a bias b (N) of the foot's
  normal reaction, from the ankle force sensor: the measured fn0 against the controller's
  one-step prediction with its current estimate (innovation fn0 - fn0_pred(theta) - b,
  sensitivity d fn0_pred / d theta by a finite difference of the compiled step). The bias
  takes what s cannot explain (the body's own mass error, seen when no contact is
  loaded); theta is learnt when contacts carry load.
- the same filter on the tangential reaction ft0 estimates the friction coefficient's
  scale (the foot and the contact points share mu); the QP's friction rows use it.
- :class:`ContactShift` (off by default: measured to harm): the reference moved so that
  each loaded point sits at y_ref / s (and moves at ydot_ref / s): dq minimises
  sum_i w_i (J_i dq - dy_i)^2 + lam |dq|^2 with
  dy_i = y_ref,i (1 / s - 1) capped at ``max_shift``, w_i = fn_i / (fn_i + load) from the
  nominal law at the reference, J_i the vertical rows of the contact Jacobians; the same
  matrix maps the rate corrections (the rate of a capped dy_i is zero).

Nothing here sees the sample's true parameters: only the measured state and foot reaction
and the nominal model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from getup.io.names import NLINK
from getup.model.contact import normal_force
from getup.model.kinematics import contact_velocities, joint_positions
from getup.model.params import ContactParams, ModelParams
from getup.sim.fastcall import FastCall


@dataclass(frozen=True)
class ComplianceSettings:
    """Stiffness estimate and reference shift of the ``qp`` controller.

    Attributes
    ----------
    enabled : bool
        Estimate s (False: the nominal stiffness throughout).
    shift : bool
        Also shift the reference by :class:`ContactShift` (measured: it harms, see
        docs/notes.md).
    mu : bool
        Estimate the friction coefficient too (:class:`StiffnessFilter` on the tangential
        reaction, theta = log of the mu scale); the QP's friction rows use the estimate.
        Off: measured to harm (the one-step sensitivity of ft0 to mu is small, the stiff
        friction mode settles within the step, so the estimate drifts).
    mu_std, mu_walk, mu_max : float
        Prior and random-walk standard deviations and bound of log mu scale.
    theta_std : float
        Prior standard deviation of theta = log s (prior mean 0: the nominal law).
    theta_walk : float
        Random-walk standard deviation of theta per step.
    bias_std : float
        Prior standard deviation of the normal-reaction bias, N.
    bias_walk : float
        Random-walk standard deviation of that bias per step, N.
    noise : float
        Standard deviation of the fn0 innovation not explained by theta and b, N.
    theta_max : float
        |theta| is kept below this (s within [e^-theta_max, e^theta_max]).
    fd : float
        Step in theta of the finite-difference sensitivity.
    load : float
        A point's nominal force at which its height correction weighs 1/2, N.
    max_shift : float
        Largest height correction of a point, m.
    reg : float
        Regularisation lam of the least-squares joint shift, m^2 / rad^2.
    """

    enabled: bool = True
    shift: bool = False
    mu: bool = False
    mu_std: float = 0.2
    mu_walk: float = 1.0e-3
    mu_max: float = 0.5
    theta_std: float = 0.7
    theta_walk: float = 1.0e-3
    bias_std: float = 40.0
    bias_walk: float = 0.5
    noise: float = 10.0
    theta_max: float = 2.0
    fd: float = 0.05
    load: float = 5.0
    max_shift: float = 0.02
    reg: float = 1.0e-4


class StiffnessFilter:
    """Kalman filter on (theta, b) from one component of the foot reaction (module
    docstring): theta the log of a parameter's scale (kappa by default, or mu with
    ``friction``) and b that component's bias, N."""

    def __init__(self, settings: ComplianceSettings, friction: bool = False) -> None:
        self.s = settings
        std, walk = ((settings.mu_std, settings.mu_walk) if friction
                     else (settings.theta_std, settings.theta_walk))
        self.bound = settings.mu_max if friction else settings.theta_max
        self.m = np.zeros(2)
        self.P = np.diag([std ** 2, settings.bias_std ** 2])
        self.Qw = np.diag([walk ** 2, settings.bias_walk ** 2])
        self.updates = 0

    @property
    def theta(self) -> float:
        """Estimate of log s."""
        return float(self.m[0])

    @property
    def bias(self) -> float:
        """Estimate of the normal-reaction bias, N."""
        return float(self.m[1])

    def update(self, innovation: float, sensitivity: float) -> None:
        """One measurement: ``innovation`` = fn0 - fn0_pred(theta) (N, b not subtracted),
        ``sensitivity`` = d fn0_pred / d theta (N); then the random-walk prediction.

        Parameters
        ----------
        innovation : float
            Measured minus predicted foot reaction component, N (b not subtracted).
        sensitivity : float
            Derivative of the predicted component with respect to theta, N.
        """
        h = np.array([sensitivity, 1.0])
        nu = innovation - self.m[1]
        S = h @ self.P @ h + self.s.noise ** 2
        gain = self.P @ h / S
        self.m = self.m + gain * nu
        self.m[0] = float(np.clip(self.m[0], -self.bound, self.bound))
        self.P = self.P - np.outer(gain, h @ self.P) + self.Qw
        self.P = 0.5 * (self.P + self.P.T)
        self.updates += 1


def shift_function(model: ModelParams, cp: ContactParams) -> ca.Function:
    """``shift(q, qd) -> (y (5), Jy (5, 5), ydot (5), fn (5))``: heights, their Jacobian
    d y / d q, vertical rates (m, m/rad, m/s) and nominal normal forces (N) of O1..O5.

    Parameters
    ----------
    model : ModelParams
        The nominal body.
    cp : ContactParams
        The nominal contact law, for fn.

    Returns
    -------
    casadi.Function
    """
    q, qd = ca.SX.sym("q", NLINK), ca.SX.sym("qd", NLINK)
    y = joint_positions(model, q)[1, 1:].T
    ydot = contact_velocities(model, q, qd)[1, :].T
    return ca.Function("contact_shift", [q, qd],
                       [y, ca.densify(ca.jacobian(y, q)), ydot, normal_force(y, cp)],
                       ["q", "qd"], ["y", "Jy", "ydot", "fn"])


class ContactShift:
    """The reference correction of a stiffness scale s (module docstring)."""

    def __init__(self, model: ModelParams, cp: ContactParams,
                 settings: ComplianceSettings) -> None:
        self.s = settings
        self._f = FastCall(shift_function(model, cp))

    def __call__(self, x_ref: np.ndarray, theta: float) -> np.ndarray:
        """Correction (10,) to add to the reference state x_ref (10,) for s = e^theta."""
        if theta == 0.0:
            return np.zeros(2 * NLINK)
        y, J, ydot, fn = (a.copy() for a in self._f(x_ref[:NLINK], x_ref[NLINK:]))
        J = J.reshape(NLINK, NLINK, order="F")
        scale = math.exp(-theta) - 1.0
        w = fn / (fn + self.s.load)
        dy = y * scale
        dyd = np.where(np.abs(dy) < self.s.max_shift, ydot * scale, 0.0)  # d/dt of dy
        dy = np.clip(dy, -self.s.max_shift, self.s.max_shift)
        JW = J.T * w
        Mat = JW @ J + self.s.reg * np.eye(NLINK)
        sol = np.linalg.solve(Mat, JW @ np.column_stack([dy, dyd]))
        return np.r_[sol[:, 0], sol[:, 1]]
