"""MuJoCo's options for getup's bodies: one documented, physically argued default.

Every number here is recorded in a MuJoCo simulation's ``plant`` (docs/mujoco.md gives the
measurements behind them).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

from getup.io.records import ConfigError

INTEGRATORS = ("implicitfast", "implicit", "euler", "rk4")
CONES = ("elliptic", "pyramidal")
GEOMETRIES = ("points", "capsules")

CAPSULE_RADII = (0.05, 0.07, 0.11, 0.045, 0.04)
"""Radii of the ``capsules`` geometry's links (shank, thigh, trunk, upper arm, forearm +
hand), m: half the depth of an adult's limb or trunk (what a real body has)."""


@dataclass(frozen=True)
class MujocoSettings:
    """MuJoCo's options (SI units).

    Attributes
    ----------
    timestep : float
        MuJoCo's step, s, at most; the control period dt is cut into
        ``ceil(dt / timestep)`` equal sub-steps (1.25 ms: two at the default dt of 2.5 ms).
        A stiff contact needs a step of at most half its time constant (at 2.5 ms the
        0.005 s contact chatters).
    integrator : str
        ``implicitfast``: with ``euler`` the light foot against the ankle blew up within
        15 ms; the implicit integrators damp that mode.
    cone : str
        ``elliptic``: MuJoCo's pyramidal cone lets a loaded foot creep (1.1 mm/s at a
        friction use of 0.05-0.1).
    impratio : float
        Ratio of frictional to normal constraint impedance; 10 cuts the creep of the
        elliptic cone to 2-5 mm over a plan.
    solref : tuple of 2 floats
        (time constant s, damping ratio) of every contact: a stiff, critically damped
        contact (the law's 6.7 mm at full weight is far softer than a floor).
    solimp : tuple of 5 floats
        (d0, dwidth, width m, midpoint, power) of the contact impedance.
    foot_mass : float
        Mass of the foot (a box sole), kg: the planner's foot is massless, MuJoCo's
        free foot needs a mass; 1 kg is an adult's foot.
    sole_thickness, sole_width : float
        The box sole's height (below the ankle) and width, m.
    geometry : str
        ``points``: spheres of ``point_radius`` at the five contact points O1..O5 (the
        plan's contacts); ``capsules``: each link a capsule of :data:`CAPSULE_RADII`.
    point_radius : float
        Radius of the contact spheres, m (1 mm: the plan's contacts are points).
    settle : float
        Seconds the body settles on the floor with its joints locked (equality
        constraints) before t = 0.
    settle_free : float
        Seconds the body then rests with its joints free under the plan's first torques, so
        that t = 0 is a rest state of MuJoCo's floor under them (the locked pose rests as the
        law's millimetres share its load, not as the floor does: robust T3's foot hangs
        7.3 mm after the locked settle; after 0.1 s free it is down).
    stiffness_scale : float
        Factor on the contact stiffness (a Monte-Carlo sample's ``kappa_scale``): MuJoCo's
        stiffness goes as 1 / timeconst^2 at a fixed damping ratio, so the time constant
        is divided by its square root.
    """

    timestep: float = 0.00125
    integrator: str = "implicitfast"
    cone: str = "elliptic"
    impratio: float = 10.0
    solref: tuple[float, float] = (0.005, 1.0)
    solimp: tuple[float, float, float, float, float] = (0.95, 0.99, 0.001, 0.5, 2.0)
    foot_mass: float = 1.0
    sole_thickness: float = 0.02
    sole_width: float = 0.10
    geometry: str = "points"
    point_radius: float = 0.001
    settle: float = 0.3
    settle_free: float = 0.1
    stiffness_scale: float = 1.0

    def __post_init__(self) -> None:
        self.check()

    def check(self) -> None:
        """Refuse a value outside its range with a :class:`ConfigError` naming the field."""
        def bad(field: str, why: str) -> ConfigError:
            return ConfigError(f"mujoco.{field}: {getattr(self, field)!r} {why}", field=field)

        positive = ("timestep", "impratio", "foot_mass", "sole_thickness", "sole_width",
                    "point_radius", "stiffness_scale")
        for name in positive:
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) \
                    or v <= 0:
                raise bad(name, "must be a positive number")
        if not 1e-5 <= self.timestep <= 0.01:
            raise bad("timestep", "is outside [1e-05, 0.01] s")
        for name, allowed in (("integrator", INTEGRATORS), ("cone", CONES),
                              ("geometry", GEOMETRIES)):
            if getattr(self, name) not in allowed:
                raise bad(name, f"is not one of {', '.join(allowed)}")
        if len(self.solref) != 2 or not all(v > 0 for v in self.solref):
            raise bad("solref", "must be (time constant > 0 s, damping ratio > 0)")
        d0, dw = self.solimp[:2] if len(self.solimp) == 5 else (0.0, 0.0)
        if len(self.solimp) != 5 or not (0 < d0 < 1 and 0 < dw < 1) or self.solimp[2] <= 0:
            raise bad("solimp", "must be five numbers (d0, dwidth in (0, 1), width > 0 m, "
                                "midpoint, power)")
        for name in ("settle", "settle_free"):
            if not 0 <= getattr(self, name) <= 10:
                raise bad(name, "is outside [0, 10] s")

    def substeps(self, dt: float) -> int:
        """MuJoCo steps per control period dt (s): the fewest with a step <= timestep."""
        return max(1, math.ceil(dt / self.timestep - 1e-9))

    def contact_solref(self) -> tuple[float, float]:
        """solref with the stiffness scale applied: (timeconst / sqrt(scale), damping ratio)."""
        return (self.solref[0] / math.sqrt(self.stiffness_scale), self.solref[1])

    def record(self) -> dict:
        """The settings as summary.json keeps them."""
        return {**asdict(self), "solref": list(self.solref), "solimp": list(self.solimp)}
