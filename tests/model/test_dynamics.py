"""Equations of motion: the compressed form (a) against the Lagrangian reference (b)."""

import casadi as ca
import numpy as np
import pytest

from getup.model import dynamics
from getup.model.params import load_model

MODEL = load_model()
RNG = np.random.default_rng(20261212)
STATES = [(RNG.uniform(-np.pi, np.pi, 5), RNG.uniform(-5, 5, 5)) for _ in range(20)]


@pytest.fixture(scope="module")
def forms():
    return dynamics.terms_function(MODEL, "compressed"), dynamics.terms_function(MODEL, "reference")


def test_inertia_matrix_is_symmetric_positive_definite(forms):
    compressed, _ = forms
    for q, qd in STATES:
        B = np.array(compressed(q, qd)[0])
        assert np.allclose(B, B.T, atol=1e-12)
        # The smallest eigenvalue is bounded below by the smallest link inertia (forearm).
        assert np.linalg.eigvalsh(B).min() > 1e-3


def test_compressed_equals_reference(forms):
    compressed, reference = forms
    for q, qd in STATES:
        for a, b, name in zip(compressed(q, qd), reference(q, qd), "BCG"):
            assert np.max(np.abs(np.array(a) - np.array(b))) < 1e-10, name


def test_coriolis_matrix_makes_bdot_minus_2c_skew():
    q_sym, qd_sym = ca.SX.sym("q", 5), ca.SX.sym("qd", 5)
    B, C, _ = dynamics.compressed_terms(MODEL, q_sym, qd_sym)
    Bdot = ca.jtimes(B, q_sym, qd_sym)
    N = ca.Function("N", [q_sym, qd_sym], [Bdot - 2 * C])
    for q, qd in STATES[:5]:
        M = np.array(N(q, qd))
        assert np.max(np.abs(M + M.T)) < 1e-10


def test_compressed_graph_is_much_smaller(forms):
    compressed, reference = forms
    # Measured: 200 against 3793 SX nodes (the README quotes these numbers).
    assert compressed.n_nodes() < 0.1 * reference.n_nodes()


def test_static_gravity_torque_by_hand():
    # Everything horizontal along +x: the ankle carries the moment of every COM about O0.
    q = np.zeros(5)
    _, _, G = dynamics.terms_function(MODEL)(q, np.zeros(5))
    a, c, m = map(np.asarray, (MODEL.a, MODEL.c, MODEL.m))
    x_com = np.concatenate([[0.0], np.cumsum(a)[:-1]]) + a - c
    assert float(G[0]) == pytest.approx(MODEL.g * np.dot(m, x_com), rel=1e-12)
    # The elbow carries the forearm alone, its COM at a5 - c5 from the elbow.
    assert float(G[4]) == pytest.approx(MODEL.g * m[4] * (a[4] - c[4]), rel=1e-12)
