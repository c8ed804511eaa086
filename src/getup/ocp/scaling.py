"""Units of the decision variables and constraint rows the solver sees (all O(1)).

The solver works on x = physical value / scale; the rows of a stage are divided by the
scales below so that IPOPT's tolerances mean the same on every block.
"""

U_SCALE = 100.0
"""N m: one unit of a torque variable, and of the dynamic defect rows (6b)."""

QD_SCALE = 2.0
"""rad/s: one unit of a rate variable."""

FOOT_UNITS = 30.0
"""The steady-foot rows count in units of M g / FOOT_UNITS (23 N for the Table I body).
Chosen over M g, M g / 10 and M g / 100 on the 20 bench cells (docs/notes.md)."""
