"""Executing a trajectory: the simulated plant, the controllers (open, tvlqr, qp), one simulation
and a Monte Carlo (docs/simulation.md). Imports io, model and ocp's JIT, never the planner's
solver."""

DT = 0.0025
"""Default step of plant and controller, s (400 Hz; why, in docs/simulation.md). Here, where
importing it loads no CasADi: the CLI's help and a sweep spec's ``[simulate]`` read it."""

ENGINES = ("getup", "mujoco")
"""The plants a simulation runs on (SPEC, Simulation, Engines): getup's own (a welded foot,
the run's contact law) and MuJoCo's (``getup.sim.mujoco``, docs/mujoco.md)."""
