"""Executing a trajectory: the simulated plant, the controllers (open, tvlqr, qp), one simulation
and a Monte Carlo (docs/simulation.md). Imports io, model and ocp's JIT, never the planner's
solver.

Its public names (loaded on first use, :mod:`getup._lazy`, besides the constants below, which
load nothing): :func:`setup_simulation` (what ``getup simulate`` does), the Monte Carlo, the
controllers' kinds, MuJoCo's settings, sensors and MJCF, the landings of a simulation. One
simulation is :func:`getup.simulate` (its module here has the same name).
"""

from __future__ import annotations

from getup._lazy import lazy_names

DT = 0.0025
"""Default step of plant and controller, s (400 Hz; why, in docs/simulation.md). Here, where
importing it loads no CasADi: the CLI's help and a sweep spec's ``[simulate]`` read it."""

ENGINES = ("getup", "mujoco")
"""The plants a simulation runs on (SPEC, Simulation, Engines): getup's own (a welded foot,
the run's contact law) and MuJoCo's (``getup.sim.mujoco``, docs/mujoco.md)."""

DT_RANGE = (0.0005, 0.02)
"""Allowed step, s (``simulate(dt=...)``, ``--dt``): the plant is stiff (its friction mode is
about -3.4e3 1/s), so an L-stable scheme is needed below 1 ms, and beyond 20 ms the control
period is too slow for the foot (an unstable mode doubles in 35-55 ms)."""
KICK_MAX = 100.0
"""The largest Monte-Carlo kick, rad/s (``run_montecarlo(kick=...)``, ``--kick``, a sweep's
``[simulate]``): far beyond any joint's rate limit (20 rad/s), so no plant survives it."""

_API = {
    "getup.sim.setup": ("SimulationSetup", "setup_simulation", "mujoco_xml", "mujoco_settings",
                        "mujoco_sensors"),
    "getup.sim.montecarlo": ("run_montecarlo",),
    "getup.sim.controllers": ("KINDS",),
    "getup.sim.mujoco.settings": ("GEOMETRIES", "MujocoSettings"),
    "getup.sim.mujoco.sensors": ("Sensors",),
    "getup.sim.mujoco.mjcf": ("write_mjcf",),
    "getup.sim.landings": ("landings_line", "simulation_landings"),
}
"""The modules of the public names, and the names each defines."""

__all__ = sorted(["DT", "DT_RANGE", "ENGINES", "KICK_MAX",
                  *(name for names in _API.values() for name in names)])

__getattr__, __dir__ = lazy_names(__name__, _API)
