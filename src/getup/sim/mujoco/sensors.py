"""What a controller is given in a MuJoCo simulation: :class:`Sensors`.

getup's controllers model a welded foot: their state's q_1 is the shank's angle from the
ground and their "measured" foot reaction is the force the (massless) foot exerts on the
shank. On MuJoCo's free foot these are measurements to choose, recorded in the summary's
``controller.sensors``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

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


@dataclass(frozen=True)
class Sensors:
    """The controller's sensors in a MuJoCo simulation.

    Attributes
    ----------
    joint_state : str
        See :data:`JOINT_STATES`.
    foot : str
        See :data:`FOOT_FEEDS`.
    """

    joint_state: str = "ground"
    foot: str = "ankle"

    def __post_init__(self) -> None:
        for name, allowed in (("joint_state", JOINT_STATES), ("foot", FOOT_FEEDS)):
            if getattr(self, name) not in allowed:
                raise ConfigError(f"sensors.{name}: {getattr(self, name)!r} is not one of "
                                  f"{', '.join(allowed)}", field=name)

    def record(self) -> dict:
        """For the summary's ``controller.sensors`` (no noise, no delay)."""
        return {**asdict(self), "noise": None, "delay_steps": 0}
