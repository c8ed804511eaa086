"""Controllers that play a trajectory on the plant: ``open`` and ``tvlqr`` (``qp`` builds on
``tvlqr`` in :mod:`getup.sim.foot_qp`; ``robot``, on a robot's sensors, is
:mod:`getup.sim.robot`).

All run at the plant's step (the control period is dt, zero-order hold) and see the
full state. Their model is the run's nominal body and contact law (never the perturbed
plant of a Monte Carlo sample): they share the compiled step of :mod:`getup.sim.plant`,
evaluated with the nominal parameter vector.

- ``open``: the planned torque of the interval holding t.
- ``tvlqr``: u = u_ff + K_k (x_ref,k - x), K_k from a backward Riccati pass (NumPy) on the
  step linearised along the reference, A_k = dx1/dx0, B_k = dx1/du at (x_ref,k, u_ff,k)
  by the implicit-function theorem; clipped to the torque limits. The state weight adds
  the capture point's error where the trajectory stands on its foot (:class:`LqrWeights`).
"""

from __future__ import annotations

import time
from dataclasses import asdict

import casadi as ca
import numpy as np

from getup.model.kinematics import capture_point
from getup.sim.lqr import DEFAULT_WEIGHTS, LqrWeights, riccati
from getup.sim.plant import NX, Plant
from getup.sim.reference import Reference

KINDS = ("open", "tvlqr", "qp", "robot")
"""The controllers by name (``getup simulate --controller``)."""


def capture_rows(model, x: np.ndarray) -> np.ndarray:
    """d xi / dx (M, 10) at the states x (M, 10), xi = x_com + v_com,x / sqrt(g / y_com)
    (y_com floored at 5 cm: lying, the foot carries little and the weight fades it).

    Parameters
    ----------
    model : ModelParams
    x : ndarray, shape (M, 10)
        States [q (rad), qd (rad/s)].

    Returns
    -------
    ndarray, shape (M, 10)
        Row k: d xi / dx at x[k], m/rad and m s/rad.
    """
    q, qd = ca.SX.sym("q", 5), ca.SX.sym("qd", 5)
    xi = capture_point(model, q, qd, y_floor=0.05)
    f = ca.Function("dxi", [q, qd], [ca.jacobian(xi, ca.vertcat(q, qd))])
    return np.asarray(f.map(len(x))(x[:, :5].T, x[:, 5:].T)).reshape(len(x), NX)


class Controller:
    """Base: the reference on the step grid and the torque limits.

    Parameters
    ----------
    ref : Reference
    model_plant : Plant
        The controller's model: the nominal plant; ``model_plant.p`` is its parameter vector
        (:class:`getup.sim.plant.Param`).
    times : ndarray (M,)
        Start time of each step, s.
    u_max : ndarray (5,)
        Torque limits, N m.
    """

    kind = "open"

    def __init__(self, ref: Reference, model_plant: Plant, times: np.ndarray,
                 u_max: np.ndarray) -> None:
        self.ref, self.nominal, self.times = ref, model_plant, times
        self.u_max = np.asarray(u_max, dtype=float)
        q, qd = ref.state(times)
        self.x_ref = np.hstack([q, qd])
        self.u_ff = ref.torque(times)
        self.saturated = 0
        self.wall = {"setup": 0.0, "linearise": 0.0, "qp": 0.0}

    def params(self) -> dict:
        """The controller's parameters for summary.json."""
        return {"kind": self.kind}

    def clip(self, u: np.ndarray) -> np.ndarray:
        """u limited to +-u_max; counts the step as saturated if any joint hit its limit."""
        out = np.clip(u, -self.u_max, self.u_max)
        if np.any(np.abs(out) >= self.u_max * (1 - 1e-9)):
            self.saturated += 1
        return out

    def __call__(self, k: int, x: np.ndarray, measured: np.ndarray | None) -> np.ndarray:
        """Torque (5,) for step k at state x; ``measured`` the last step's foot reaction."""
        return self.clip(self.u_ff[k])


class Tvlqr(Controller):
    """Feed-forward plus time-varying LQR (see module docstring)."""

    kind = "tvlqr"

    def __init__(self, ref, model_plant, times, u_max, weights: LqrWeights = DEFAULT_WEIGHTS,
                 cache: dict | None = None):
        super().__init__(ref, model_plant, times, u_max)
        t0 = time.perf_counter()
        self.weights = weights
        self.R = weights.u * np.eye(5)
        key = ("lqr", weights, len(times), model_plant.dt)
        if cache is not None and key in cache:
            self.K, self.P, self.lin_ref = cache[key]
            return
        M = len(times)
        A, B = np.zeros((M, NX, NX)), np.zeros((M, NX, 5))
        Fx, Fu = np.zeros((M, 2, NX)), np.zeros((M, 2, 5))
        r_ref, drift = np.zeros((M, 2)), np.zeros((M, NX))
        z = model_plant.guess()
        x_next = np.vstack([self.x_ref[1:], self.x_ref[-1:]])
        for k in range(M):
            st, A[k], B[k], Fx[k], Fu[k] = model_plant.linearise(self.x_ref[k], self.u_ff[k], z)
            z = st.z
            r_ref[k], drift[k] = st.reaction, st.x1 - x_next[k]
        Q = np.diag([weights.q] * 5 + [weights.qd] * 5)
        Qk = Q
        if weights.capture:
            c = capture_rows(model_plant.model, self.x_ref) * (r_ref[:, 1:2]
                                                                / model_plant.model.weight)
            Qk = Q + weights.capture * np.einsum("ki,kj->kij", c, c)
        self.K, self.P = riccati(A, B, Qk, self.R, Q)
        self.lin_ref = {"A": A, "B": B, "Fx": Fx, "Fu": Fu, "r": r_ref, "d": drift}
        self.wall["setup"] = time.perf_counter() - t0
        if cache is not None:
            cache[key] = (self.K, self.P, self.lin_ref)

    def params(self) -> dict:
        """The summary's ``controller`` entry: kind, LQR weights, control period (s)."""
        return {"kind": self.kind, "weights": asdict(self.weights),
                "period": float(self.nominal.dt)}

    def lqr(self, k: int, x: np.ndarray) -> np.ndarray:
        """The unclipped LQR torque of step k.

        Parameters
        ----------
        k : int
            Step index.
        x : ndarray, shape (10,)
            State [q (rad), qd (rad/s)].

        Returns
        -------
        ndarray, shape (5,)
            u_ff,k - K_k (x - x_ref,k), N m.
        """
        return self.u_ff[k] - self.K[k] @ (x - self.x_ref[k])

    def __call__(self, k, x, measured):
        return self.clip(self.lqr(k, x))
