"""The trajectory as a reference signal on the simulation's time grid.

The implicit midpoint rule of the trajectory (eq. 6a: q_(k+1) - q_k = h (qd_k + qd_(k+1)) / 2)
is exactly the integral of rates that are linear on each interval, so the reference takes
qd(t) piecewise linear between the nodes and q(t) its piecewise quadratic integral; both
are continuous and consistent with each other. The feed-forward torque is the trajectory's u_k,
held over interval k. After the horizon T the reference holds the trajectory's final node at rest
with the last planned torque.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Reference:
    """The trajectory's nodes t (N+1,) s, q and qd (N+1, 5), u (N, 5) N m."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    u: np.ndarray

    @property
    def T(self) -> float:
        """Horizon of the trajectory, s."""
        return float(self.t[-1])

    def interval(self, t: np.ndarray) -> np.ndarray:
        """Index k of the interval holding each time (N - 1 past the end), int array."""
        k = np.searchsorted(self.t, np.asarray(t, dtype=float), side="right") - 1
        return np.clip(k, 0, len(self.u) - 1)

    def state(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Reference angles and rates at times t (K,): q (K, 5) rad, qd (K, 5) rad/s."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        k = self.interval(t)
        h = self.t[k + 1] - self.t[k]
        tau = np.clip(t - self.t[k], 0.0, h)[:, None]
        v0, v1 = self.qd[k], self.qd[k + 1]
        qd = v0 + (v1 - v0) * tau / h[:, None]
        q = self.q[k] + v0 * tau + (v1 - v0) * tau ** 2 / (2.0 * h[:, None])
        after = t >= self.T
        q[after], qd[after] = self.q[-1], 0.0
        return q, qd

    def torque(self, t: np.ndarray) -> np.ndarray:
        """Feed-forward torques (K, 5) N m: u_k on [t_k, t_(k+1)), u_(N-1) after T."""
        return self.u[self.interval(t)]


def from_trajectory(traj: dict[str, np.ndarray]) -> Reference:
    """The reference of a run folder's ``trajectory.npz`` arrays."""
    return Reference(t=np.asarray(traj["t"], float), q=np.asarray(traj["q"], float),
                     qd=np.asarray(traj["qd"], float), u=np.asarray(traj["u"], float))
