"""The tolerance of each row of ``getup check``.

The physics rows are judged against what IPOPT leaves on a converged run: the planner
scales its defect rows by 100 N m (per unit h), its rates by 2 rad/s and its torques by
100 N m, and IPOPT relaxes a bound by 1e-8 max(1, |bound|) in those scaled variables. The
two constants below restate those scales as numbers of the run-folder contract; nothing
is imported from the planner (see :mod:`getup.check`).
"""

from __future__ import annotations

TOL = {
    "kinematic defect (6a)": 1e-5,      # rad
    "dynamic defect (6b)": 0.05,        # N m, RNEA torque minus the stored u
    "pseudo-static": 0.05,              # N m, G - J^T fc minus the stored u
    "foot reaction": 0.5,               # N, joint-1 force of the RNEA against foot[:, :2]
    "contact law": 0.5,                 # N, the law against the stored fc; 0 outside F
    "friction cone": 0.5,               # N, |ft0| - mu fn0 (or friction * mu fn0)
    "foot normal force (5a)": 0.5,      # N, 0 (or fn_min) - fn0
    "centre of pressure": 0.5,          # N m, the paper's (5c) on u_1 against the sole
    "exact centre of pressure": 0.5,    # N m, u_1 - h0 ft0 against the sole (x_p fn0)
    "non-penetration": 1e-5,            # m, below 0 (or the clearance) outside F
    "approach speed": 1e-4,             # m/s, a margin set's landing-speed limit in F
    "contact friction": 0.5,            # N, |ft_i| - contact_friction mu fn_i in F
    "force off the ground": 0.01,       # M g at points of F > 1 mm up (information)
    "joint positions P": 1e-9,          # m, stored P against forward kinematics
    "start pose": 1e-9,                 # rad
    "rest at start and end": 1e-9,      # rad/s
    "goal box": 1e-6,                   # rad, beyond goal_tol
    "joint bounds": 1e-6,               # rad
    "rate bounds": 1e-6,                # rad/s beyond qd_max, times max(1, qd_max / 2 rad/s)
    "torque bounds": 1e-5,              # N m beyond u_max, times max(1, u_max / 100 N m)
    "start torques": 1e-6,              # N m beyond u_max of the fixed interval-0 torques
    "warm start file": 0.0,             # a multi-stage run must have warmstart.npz
}
"""Worst allowed value of each row, in the row's unit. The two bound rows scale with the
bound (:func:`bound_tolerances`), 50 and 10 times above IPOPT's relaxation of it."""

QD_UNIT = 2.0
"""rad/s: the planner's unit of a rate variable (IPOPT relaxes bounds in these units)."""
U_UNIT = 100.0
"""N m: the planner's unit of a torque variable."""


def bound_tolerances(bounds: dict) -> dict[str, float]:
    """The rate and torque rows' tolerances for these bounds.

    Parameters
    ----------
    bounds : dict
        ``summary["bounds"]``: ``qd_max`` (rad/s) and ``u_max`` (5 values, N m), each optional.

    Returns
    -------
    dict of str to float
        ``"rate bounds"`` (rad/s) and ``"torque bounds"`` (N m) where the bound is given.
    """
    out = {}
    if "qd_max" in bounds:
        out["rate bounds"] = TOL["rate bounds"] * max(1.0, float(bounds["qd_max"]) / QD_UNIT)
    if "u_max" in bounds:
        out["torque bounds"] = TOL["torque bounds"] * max(
            1.0, max(float(v) for v in bounds["u_max"]) / U_UNIT)
    return out
