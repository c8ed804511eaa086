"""What a controller is given in a MuJoCo simulation: :class:`Sensors` and its
:class:`Observer` (noise and delay).

getup's controllers model a welded foot: their state's q_1 is the shank's angle from the
ground and their "measured" foot reaction is the force the (massless) foot exerts on the
shank. On MuJoCo's free foot these are measurements to choose, recorded in the summary's
``controller.sensors``, with white Gaussian noise on each and a delay of whole control
periods.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import asdict, dataclass

import numpy as np

from getup.io.records import ConfigError

JOINT_STATES = ("ground", "encoders")
"""q_1, qd_1 given to the controller: ``ground``, the shank's angle from the ground (the
foot's pitch plus the ankle's angle, as an IMU on the foot gives it: the controllers' own
coordinate); ``encoders``, the ankle's encoder alone."""
FOOT_FEEDS = ("sole", "ankle", "none")
"""The last period's foot reaction given to the controller: ``sole``, the ground's force on
the sole (its contacts summed); ``ankle``, the ankle's force sensor (the foot's force on the
shank, what the controllers' massless foot predicts); ``none``, nothing (the ``qp``
controller's bias and stiffness estimate then stay at zero)."""

NOISE = {"encoder_noise": 1e-4, "rate_noise": 0.02, "force_noise": 2.0}
"""The documented noise of ``--noise`` (standard deviations): encoders 1e-4 rad (a 16-bit
absolute encoder's step is 9.6e-5 rad; with the play of a geared joint); the rate estimate
0.02 rad/s (such an encoder differenced at 400 Hz: sqrt(2) 2.8e-5 rad / 2.5 ms =
0.016 rad/s); the foot's force sensor 2 N on each component (0.2 % of a 1 kN range)."""
ESTIMATORS = ("none", "predict")
"""What the controller makes of its measurements: ``none``, uses them as they come;
``predict``, :class:`getup.sim.mujoco.estimator.Predictor` (its own model's one-step
prediction corrected by them, then carried over the delay)."""
DELAY = 1
"""The delay of ``--delay``: one control period (2.5 ms), the sensor read while the last
torque is applied."""


@dataclass(frozen=True)
class Sensors:
    """The controller's sensors in a MuJoCo simulation.

    Attributes
    ----------
    joint_state : str
        See :data:`JOINT_STATES`.
    foot : str
        See :data:`FOOT_FEEDS`.
    encoder_noise : float
        Standard deviation of the joint angles' noise, rad (each joint, every period).
    rate_noise : float
        Standard deviation of the joint rates' noise, rad/s.
    force_noise : float
        Standard deviation of the foot force's noise, N (each of ft, fn).
    delay : int
        Control periods between a measurement and the torque computed from it (0 or 1).
    estimator : str
        See :data:`ESTIMATORS`.
    rate_gain : float
        The ``predict`` estimator's correction gain on the rates, in [0, 1].
    """

    joint_state: str = "ground"
    foot: str = "ankle"
    encoder_noise: float = 0.0
    rate_noise: float = 0.0
    force_noise: float = 0.0
    delay: int = 0
    estimator: str = "none"
    rate_gain: float = 0.3

    def __post_init__(self) -> None:
        for name, allowed in (("joint_state", JOINT_STATES), ("foot", FOOT_FEEDS),
                              ("estimator", ESTIMATORS)):
            if getattr(self, name) not in allowed:
                raise ConfigError(f"sensors.{name}: {getattr(self, name)!r} is not one of "
                                  f"{', '.join(allowed)}", field=name)
        for name, hi in (("encoder_noise", 0.1), ("rate_noise", 10.0), ("force_noise", 200.0),
                         ("rate_gain", 1.0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) \
                    or not 0 <= v <= hi:
                raise ConfigError(f"sensors.{name}: {v!r} is outside [0, {hi:g}]", field=name)
        if isinstance(self.delay, bool) or self.delay not in (0, 1):
            raise ConfigError(f"sensors.delay: {self.delay!r} is not 0 or 1 control period",
                              field="delay")

    @property
    def noisy(self) -> bool:
        """Any noise at all."""
        return bool(self.encoder_noise or self.rate_noise or self.force_noise)

    def record(self) -> dict:
        """For the summary's ``controller.sensors``."""
        return {**asdict(self), "noise": {k: getattr(self, k) for k in NOISE},
                "delay_steps": self.delay}


class Observer:
    """The measurements a controller gets: noise added, then held back ``delay`` periods.

    Parameters
    ----------
    sensors : Sensors
    seed : int or sequence of int, optional
        Seed of the noise's :func:`numpy.random.default_rng` (a Monte Carlo gives each
        sample its own).
    """

    def __init__(self, sensors: Sensors, seed=0) -> None:
        self.s = sensors
        self.rng = np.random.default_rng(seed)
        self.queue: deque = deque()

    def __call__(self, x: np.ndarray, force: np.ndarray | None
                 ) -> tuple[np.ndarray, np.ndarray | None]:
        """This period's (state, foot force) in; the controller's (state, foot force) out."""
        s = self.s
        if s.noisy:
            x = x.copy()
            x[:5] += s.encoder_noise * self.rng.standard_normal(5)
            x[5:] += s.rate_noise * self.rng.standard_normal(5)
            if force is not None:
                force = force + s.force_noise * self.rng.standard_normal(2)
        self.queue.append((x, force))
        if len(self.queue) > s.delay + 1:
            self.queue.popleft()
        return self.queue[0]
