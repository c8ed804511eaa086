"""Executing a plan: the simulated plant, the controllers (open, tvlqr, qp), one simulation
and a Monte Carlo (docs/simulation.md). Imports io, model and ocp's JIT, never the planner's
solver."""
