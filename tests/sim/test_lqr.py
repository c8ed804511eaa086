"""The LQR's Riccati pass and the capture-point rows of its state weight."""

import numpy as np
import pytest

from getup.sim.lqr import riccati


def _system(rng, M=40, n=4, m=2):
    A = np.eye(n) + 0.05 * rng.normal(size=(M, n, n))
    B = 0.1 * rng.normal(size=(M, n, m))
    return A, B


def test_the_gains_minimise_the_cost_they_are_built_for():
    """With a state weight per step, the closed loop's cost from a random start is
    e0' P0 e0, and perturbing the gains raises it (the recursion is the optimum of its
    own stage cost)."""
    rng = np.random.default_rng(5)
    A, B = _system(rng, M=25)
    M, n, m = B.shape
    Q, R = np.eye(n), 0.2 * np.eye(m)
    c = rng.normal(size=(M, n))
    Qk = Q + 2.0 * np.einsum("ki,kj->kij", c, c)
    K, P = riccati(A, B, Qk, R, Q)

    def cost(gains, e):
        total = 0.0
        for k in range(M):
            v = -gains[k] @ e
            total += e @ Qk[k] @ e + v @ R @ v
            e = A[k] @ e + B[k] @ v
        return total + e @ Q @ e

    e0 = rng.normal(size=n)
    assert cost(K, e0) == pytest.approx(e0 @ P[0] @ e0, rel=1e-9)
    for _ in range(5):
        bumped = K + 1e-3 * rng.normal(size=K.shape)
        assert cost(bumped, e0) > cost(K, e0)


def test_capture_rows_match_finite_differences(setting):
    """d(capture point)/dx of the controller's output rows against central differences of
    x_com + v_com / sqrt(g / y_com), on reference states of a real plan."""
    from getup.sim.controllers import capture_rows

    q, qd = setting.ref.state(np.linspace(0.0, setting.ref.T, 6))
    x_ref = np.hstack([q, qd])
    rows = capture_rows(setting.model, x_ref)
    m = setting.model
    a, c, mass = (np.asarray(v, dtype=float) for v in (m.a, m.c, m.m))

    def xi(x):
        angles, rates = np.cumsum(x[:5]), np.cumsum(x[5:])   # absolute link angles
        joints, vj = np.array([0.0, m.h0]), np.zeros(2)
        com, vcom = np.zeros(2), np.zeros(2)
        for i in range(5):
            d = np.array([np.cos(angles[i]), np.sin(angles[i])])
            dd = rates[i] * np.array([-np.sin(angles[i]), np.cos(angles[i])])
            com += mass[i] * (joints + (a[i] - c[i]) * d)
            vcom += mass[i] * (vj + (a[i] - c[i]) * dd)
            joints, vj = joints + a[i] * d, vj + a[i] * dd
        com, vcom = com / mass.sum(), vcom / mass.sum()
        return com[0] + vcom[0] / np.sqrt(m.g / com[1])

    for x, row in zip(x_ref, rows):
        fd = np.array([(xi(x + 1e-6 * e) - xi(x - 1e-6 * e)) / 2e-6 for e in np.eye(10)])
        assert np.allclose(row, fd, rtol=1e-5, atol=1e-7)


@pytest.fixture(scope="module")
def setting(solve_small):
    from getup.sim.simulate import load_setting

    _, run = solve_small("T2", N=30)
    return load_setting(run)
