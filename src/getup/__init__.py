"""getup: whole-body motion planning of a planar humanoid with unscheduled ground contacts.

The package implements Bonalli et al.'s two-stage direct-transcription strategy (implicit
midpoint rule, smooth penalty contacts, steady-foot balance constraints) on CasADi + IPOPT.
See README.md for the layout of the code and ``../shared/SPEC.md`` for the conventions.
"""

__version__ = "0.1.0"
