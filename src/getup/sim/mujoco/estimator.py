"""A state estimate for a controller behind noisy, late sensors: :class:`Predictor`.

With a delay of d control periods the newest measurement y is of x_(k-d). The estimate
keeps x_hat of that time: predicted by one step of the controller's own model (getup's
compiled step of the run's nominal body on a welded foot, :class:`getup.sim.plant.Plant`)
from the previous estimate under the torque then applied, and corrected towards y by fixed
gains (1 on the angles, ``rate_gain`` on the rates: a complementary filter, the model for
the fast part of the rates, the encoders for the slow). It is then predicted d more steps
with the torques applied since, which is the controller's state at k.
"""

from __future__ import annotations

from collections import deque

import numpy as np


class Predictor:
    """One-step model predictions corrected by the measurements (module docstring).

    Parameters
    ----------
    plant : getup.sim.plant.Plant
        The controller's nominal model (its step of dt).
    delay : int
        Control periods between a measurement and its use.
    angle_gain, rate_gain : float
        Correction gains in [0, 1] on the angles and on the rates.
    """

    def __init__(self, plant, delay: int, angle_gain: float = 1.0,
                 rate_gain: float = 0.3) -> None:
        self.plant, self.delay = plant, delay
        self.gain = np.r_[np.full(5, angle_gain), np.full(5, rate_gain)]
        self.z = plant.guess()
        self.x_hat: np.ndarray | None = None
        self.applied: deque = deque(maxlen=delay + 1)

    def _step(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        st = self.plant.step(x, u, self.z)
        if not st.residual <= 1e-6 or not np.all(np.isfinite(st.x1)):
            self.z = self.plant.guess()
            return x
        self.z = st.z
        return st.x1

    def __call__(self, y: np.ndarray) -> np.ndarray:
        """The estimate of the present state (10,) from the newest measurement y (10,)."""
        if self.x_hat is None or len(self.applied) <= self.delay:
            self.x_hat = y.copy()
        else:
            pred = self._step(self.x_hat, self.applied[0])
            self.x_hat = pred + self.gain * (y - pred)
        x = self.x_hat
        for u in list(self.applied)[1:] if len(self.applied) > self.delay else []:
            x = self._step(x, u)
        return x

    def applied_torque(self, u: np.ndarray) -> None:
        """Record the torque applied this period."""
        self.applied.append(np.asarray(u, dtype=float).copy())
