"""``getup check``: re-evaluate a run folder against the equations, independently.

The check reads only the run folder and rebuilds every residual from the automatic-
differentiation reference (Lagrangian B, C, G and contact Jacobians J_i by AD, COM
accelerations from AD of the COM positions), not from the compressed model the solver
used. Each check reports its worst value against a stated tolerance.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from getup.io.names import NLINK
from getup.io.records import ConfigError, build
from getup.io.runs import Run
from getup.model.contact import normal_force, tangential_force
from getup.model.dynamics import reference_terms
from getup.model.kinematics import com_positions, contact_jacobians, joint_positions
from getup.model.params import ContactParams, ModelParams

RATE_UNIT = 2.0
"""rad/s: the bound tolerances grow with the bound beyond this many rad/s (see :data:`TOL`)."""
TORQUE_UNIT = 100.0
"""N m: the torque-bound tolerance grows with the bound beyond this many N m."""

TOL = {
    "kinematic defect (6a)": 1e-5,      # rad
    "dynamic defect (6b)": 0.05,        # N m (the residual divided by h)
    "pseudo-static": 0.05,              # N m
    "contact law": 0.5,                 # N
    "foot reaction": 0.5,               # N, against the stored foot array
    "friction cone": 0.5,               # N
    "centre of pressure": 0.5,          # N m
    "non-penetration": 1e-5,            # m
    "start pose": 1e-9,                 # rad
    "rest at start and end": 1e-9,      # rad/s
    "goal box": 1e-6,                   # rad, beyond goal_tol
    "joint bounds": 1e-6,               # rad
    "rate bounds": 1e-6,                # rad/s beyond qd_max, times max(1, qd_max / 2 rad/s)
    "torque bounds": 1e-5,              # N m beyond u_max, times max(1, u_max / 100 N m)
    "start torques": 1e-6,              # N m beyond u_max of the fixed interval-0 torques
    "warm start file": 0.0,             # a multi-stage run must have warmstart.npz
}
"""Worst allowed value of each check. IPOPT relaxes a bound by 1e-8 max(1, |bound|) in the
scaled variables (the planner scales rates by RATE_UNIT and torques by TORQUE_UNIT), so
the two bound rows scale with the bound (:func:`_bound_tolerances`), 50 and 10 times above
that relaxation."""


@dataclass(frozen=True)
class CheckResult:
    """One check: its worst value, its tolerance and unit."""

    name: str
    worst: float
    tol: float
    unit: str

    @property
    def ok(self) -> bool:
        return bool(self.worst <= self.tol)

    def line(self) -> str:
        mark = "ok  " if self.ok else "FAIL"
        return (f"{mark} {self.name:24s} worst {self.worst:10.3e} {self.unit:5s} "
                f"(tolerance {self.tol:.0e})")


def _reference_functions(model: ModelParams) -> ca.Function:
    q, qd, qdd = (ca.SX.sym(n, NLINK) for n in ("q", "qd", "qdd"))
    B, C, G = reference_terms(model, q, qd)
    J = contact_jacobians(model, q)
    com = com_positions(model, q) @ np.asarray(model.m)
    Jc = ca.jacobian(com, q)
    acc = Jc @ qdd + ca.jacobian(Jc @ qd, q) @ qd
    y = joint_positions(model, q)[1, 1:].T
    xdot = ca.vertcat(*[(Ji @ qd)[0] for Ji in J])
    Jt = ca.horzcat(*[Ji.T for Ji in J])  # (5, 10): columns [J1^T ... J5^T]
    return ca.Function("ref", [q, qd, qdd], [B, C, G, Jt, acc, y, xdot],
                       ["q", "qd", "qdd"], ["B", "C", "G", "Jt", "macc", "y", "xdot"])


def check_run(run: Run) -> list[CheckResult]:
    """All checks of a run folder (see :data:`TOL`)."""
    s, tr = run.summary, run.traj
    model = build(ModelParams, s["model"], prefix="summary.json: model.")
    cp = build(ContactParams, s["contact"], prefix="summary.json: contact.")
    T = s["T"]
    if isinstance(T, bool) or not isinstance(T, (int, float)) or not T > 0:
        raise ConfigError(f"summary.json: T: {T!r} is not a positive number of seconds")
    N, T = run.N, float(T)
    h = T / N
    active_contacts = tuple(s["active_contacts"])
    stages = s.get("stages") or [{}]
    dynamic = stages[-1].get("model", "dynamic") == "dynamic"
    q, qd, u, fc, foot = tr["q"], tr["qd"], tr["u"], tr["fc"], tr["foot"]
    qb, qdb = 0.5 * (q[1:] + q[:-1]), 0.5 * (qd[1:] + qd[:-1])
    qdd = (qd[1:] - qd[:-1]) / h
    ref = _reference_functions(model).map(N)
    out = ref(q=qb.T, qd=qdb.T, qdd=qdd.T)
    B = np.array(out["B"]).reshape(NLINK, NLINK, N, order="F")
    C = np.array(out["C"]).reshape(NLINK, NLINK, N, order="F")
    G = np.array(out["G"]).T
    Jt = np.array(out["Jt"]).reshape(NLINK, 2 * NLINK, N, order="F")
    macc, y, xdot = np.array(out["macc"]).T, np.array(out["y"]).T, np.array(out["xdot"]).T
    f_flat = fc.reshape(N, 2 * NLINK)  # [ft1, fn1, ft2, fn2, ...]
    Q = u + np.einsum("jmk,km->kj", Jt, f_flat)
    kin = q[1:] - q[:-1] - h * qdb
    if dynamic:
        dyn = (np.einsum("ijk,kj->ki", B, qd[1:] - qd[:-1]) / h
               + np.einsum("ijk,kj->ki", C, qdb) + G - Q)
        reaction = macc - fc.sum(axis=1) + [0.0, model.weight]
    else:
        dyn = G - Q
        reaction = -fc.sum(axis=1) + [0.0, model.weight]
    law_fn = np.array(ca.evalf(normal_force(ca.DM(y), cp)))
    law_ft = np.array(ca.evalf(tangential_force(ca.DM(y), ca.DM(xdot), cp)))
    idx = [i - 1 for i in active_contacts]
    law_err = max(np.abs(fc[:, idx, 1] - law_fn[:, idx]).max(initial=0.0),
                  np.abs(fc[:, idx, 0] - law_ft[:, idx]).max(initial=0.0))
    outside = [i for i in range(NLINK) if i not in idx]
    law_err = max(law_err, np.abs(fc[:, outside, :]).max(initial=0.0))
    ft0, fn0, u1 = reaction[:, 0], reaction[:, 1], u[:, 0]
    b = s.get("bounds", {})
    goal, tol = np.asarray(s["q_goal"]), float(s.get("goal_tol", 0.0))
    results = [
        ("kinematic defect (6a)", np.abs(kin).max(), "rad"),
        ("dynamic defect (6b)" if dynamic else "pseudo-static", np.abs(dyn).max(), "N m"),
        ("contact law", law_err, "N"),
        ("foot reaction", np.abs(reaction - foot[:, :2]).max(), "N"),
        ("friction cone", np.max(np.abs(ft0) - cp.mu * fn0), "N"),
        ("centre of pressure", max(np.max(u1 - model.a0f * fn0), np.max(-model.a0b * fn0 - u1)),
         "N m"),
        ("non-penetration", -y[:, outside].min(initial=0.0), "m"),
        ("start pose", np.abs(q[0] - np.asarray(s["q_start"])).max(), "rad"),
        ("rest at start and end", np.abs(qd[[0, N - 1, N]]).max(), "rad/s"),
        ("goal box", max(np.abs(q[N] - goal).max() - tol, 0.0), "rad"),
    ]
    if "q_min" in b:
        over = max(np.max(np.asarray(b["q_min"]) - q), np.max(q - np.asarray(b["q_max"])), 0.0)
        results.append(("joint bounds", over, "rad"))
    if "qd_max" in b:  # nodes 0, N-1 and N are fixed at rest; the others are bounded
        results.append(("rate bounds", max(np.abs(qd).max() - float(b["qd_max"]), 0.0),
                        "rad/s"))
    if "u_max" in b:  # interval 0 holds the start pose with fixed torques, not variables
        over = np.abs(u) - np.asarray(b["u_max"])
        results.append(("torque bounds", max(over[1:].max(initial=0.0), 0.0), "N m"))
        results.append(("start torques", max(over[0].max(), 0.0), "N m"))
    if len(stages) > 1:
        results.append(("warm start file", float(run.warm is None), "files"))
    tols = {**TOL, **_bound_tolerances(b)}
    return [CheckResult(name, float(worst), tols[name], unit) for name, worst, unit in results]


def _bound_tolerances(bounds: dict) -> dict[str, float]:
    """The rate and torque rows' tolerances for these bounds (see :data:`TOL`)."""
    out = {}
    if "qd_max" in bounds:
        out["rate bounds"] = TOL["rate bounds"] * max(1.0, float(bounds["qd_max"]) / RATE_UNIT)
    if "u_max" in bounds:
        out["torque bounds"] = TOL["torque bounds"] * max(
            1.0, float(np.max(bounds["u_max"])) / TORQUE_UNIT)
    return out
