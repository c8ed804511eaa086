"""Implicit midpoint defect (eq. 6): a hand-written formula, and energy behaviour."""

import casadi as ca
import numpy as np
import pytest

from getup.model import contact, dynamics, kinematics
from getup.model.params import load_contact, load_model
from getup.ocp.transcription import defect_function, embedded_defect_function

MODEL = load_model()
RNG = np.random.default_rng(7)


def test_defect_equals_hand_formula():
    F = defect_function(MODEL)
    ref = dynamics.terms_function(MODEL, "reference")
    qs = ca.SX.sym("q", 5)
    J = ca.Function("J", [qs], kinematics.contact_jacobians(MODEL, qs))
    q0, q1 = RNG.uniform(-2, 2, 5), RNG.uniform(-2, 2, 5)
    qd0, qd1 = RNG.uniform(-3, 3, 5), RNG.uniform(-3, 3, 5)
    u, fc, h = RNG.uniform(-100, 100, 5), RNG.uniform(-300, 300, (2, 5)), 0.05
    # By hand: midpoint values, then (6a) and (6b) with the reference B, C, G.
    qb, qdb = (q0 + q1) / 2, (qd0 + qd1) / 2
    B, C, G = (np.array(v) for v in ref(qb, qdb))
    Q = u + sum(np.array(Ji).T @ fc[:, i] for i, Ji in enumerate(J(qb)))
    expected = np.concatenate([q1 - q0 - h * qdb, B @ (qd1 - qd0) + h * (C @ qdb + G.ravel() - Q)])
    got = np.array(F(q0, qd0, q1, qd1, u, fc, h)).ravel()
    assert np.allclose(got, expected, atol=1e-10)

    static = defect_function(MODEL, dynamic=False)
    got = np.array(static(q0, qd0, q1, qd1, u, fc, h)).ravel()
    assert np.allclose(got[:5], q1 - q0 - h * qdb, atol=1e-10)  # (6a) as in the full model
    assert np.allclose(got[5:], h * (G.ravel() - Q), atol=1e-10)


def test_embedded_defect_uses_contact_law_at_midpoint():
    cp = load_contact("nominal")
    active_contacts = (1, 4, 5)
    FE = embedded_defect_function(MODEL, cp, active_contacts)
    FA = defect_function(MODEL)
    qs, qds = ca.SX.sym("q", 5), ca.SX.sym("qd", 5)
    fc = contact.contact_forces(MODEL, cp, qs, qds, active_contacts)
    law = ca.Function("law", [qs, qds], [fc])
    q0 = np.array([-0.17, 1.75, -1.83, -1.3, 1.57])
    q1, qd0, qd1 = q0 + 0.01, RNG.uniform(-1, 1, 5), RNG.uniform(-1, 1, 5)
    u, h = RNG.uniform(-50, 50, 5), 0.05
    fc = law((q0 + q1) / 2, (qd0 + qd1) / 2)
    assert np.allclose(np.array(FE(q0, qd0, q1, qd1, u, h)),
                       np.array(FA(q0, qd0, q1, qd1, u, fc, h)), atol=1e-10)


def _simulate_midpoint(x, steps, h):
    """Free motion (u = 0, no contact) by the implicit midpoint rule, Newton per step."""
    F = defect_function(MODEL)
    x1, p = ca.SX.sym("x1", 10), ca.SX.sym("p", 10)
    res = F(p[:5], p[5:], x1[:5], x1[5:], ca.DM.zeros(5), ca.DM.zeros(2, 5), h)
    step = ca.Function("step", [x1, p], [res, ca.jacobian(res, x1)])
    out = []
    for _ in range(steps):
        nxt = x.copy()
        for _ in range(30):
            r, Jr = step(nxt, x)
            r = np.array(r).ravel()
            if np.max(np.abs(r)) < 1e-11:
                break
            nxt = nxt - np.linalg.solve(np.array(Jr), r)
        else:
            raise AssertionError("Newton did not converge")
        x = nxt
        out.append(x)
    return np.array(out)


def _simulate_euler(x, steps, h):
    terms = dynamics.terms_function(MODEL)
    out = []
    for _ in range(steps):
        B, C, G = (np.array(v) for v in terms(x[:5], x[5:]))
        qdd = np.linalg.solve(B, -C @ x[5:] - G.ravel())
        x = np.concatenate([x[:5] + h * x[5:], x[5:] + h * qdd])
        out.append(x)
    return np.array(out)


@pytest.fixture(scope="module")
def energy():
    f = dynamics.energy_function(MODEL)

    def total(xs):
        K, V = f(xs[:, :5].T, xs[:, 5:].T)
        return np.array(K + V).ravel()

    return total


def test_midpoint_conserves_energy_where_euler_drifts(energy):
    # A chaotic swing of the free chain (hanging below the ankle, no ground), 2000 steps of
    # 10 ms: about 1.7 J of potential energy turn into motion and back.
    x0 = np.array([-np.pi / 2 + 0.6, 0.4, -0.4, 0.5, 0.4, 0, 0, 0, 0, 0.0])
    h, steps = 0.01, 2000
    e0 = float(energy(x0[None, :])[0])
    e_mid = energy(_simulate_midpoint(x0, steps, h)) - e0
    e_eul = energy(_simulate_euler(x0, steps, h)) - e0
    swing = float(energy(x0[None, :])[0] - energy(np.r_[-np.pi / 2, np.zeros(9)][None, :])[0])
    assert swing > 1.0
    # Bounded error, a few per cent of the swing at worst, and no drift: the mean error of
    # the last 500 steps equals that of the first 500 to 0.02 J.
    assert np.max(np.abs(e_mid)) < 0.2
    assert abs(e_mid[-500:].mean() - e_mid[:500].mean()) < 0.02
    # Explicit Euler at the same step gains energy by orders of magnitude more.
    assert np.max(np.abs(e_eul)) > 1000 * np.max(np.abs(e_mid))
