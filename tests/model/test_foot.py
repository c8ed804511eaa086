"""Foot reaction from whole-body translational dynamics, and the steady-foot bounds."""

import casadi as ca
import numpy as np
import pytest

from getup.model import dynamics, foot, kinematics
from getup.model.params import load_model

MODEL = load_model()
q, qd, qdd = ca.SX.sym("q", 5), ca.SX.sym("qd", 5), ca.SX.sym("qdd", 5)
fc = ca.SX.sym("fc", 2, 5)
REACTION = ca.Function("R", [q, qd, qdd, fc], [foot.foot_reaction(MODEL, q, qd, qdd, fc)])
STANDING = np.array([np.pi / 2, 0.0, 0.0, -np.pi, 0.0])  # arms hanging along the body


def test_static_standing_foot_carries_the_weight():
    _, _, G = dynamics.terms_function(MODEL)(STANDING, np.zeros(5))
    u = np.array(G).ravel()  # u = G holds the pose still
    ft0, fn0 = np.array(REACTION(STANDING, np.zeros(5), np.zeros(5), np.zeros((2, 5)))).ravel()
    assert fn0 == pytest.approx(MODEL.weight, rel=1e-12)
    assert ft0 == pytest.approx(0.0, abs=1e-12)
    # Static balance: the centre of pressure u1 / fn0 lies under the whole-body COM.
    com = np.array(ca.Function("c", [q], [kinematics.com_positions(MODEL, q)])(STANDING))
    x_com = float(np.dot(MODEL.m, com[0])) / MODEL.total_mass
    assert u[0] / fn0 == pytest.approx(x_com, rel=1e-9)
    g = ca.Function("g", [q], [foot.foot_constraints(MODEL, 1.0, ca.DM([ft0, fn0]), u[0])])
    assert np.all(np.array(g(STANDING)) > 0)


def test_reaction_is_rate_of_linear_momentum():
    # Along a smooth motion, (ft0, fn0) - (0, Mg) equals d/dt of sum m v_COM (central differences).
    com = ca.Function("c", [q], [kinematics.com_positions(MODEL, q) @ np.asarray(MODEL.m)])

    def path(t):
        return STANDING + np.array([0.3, -0.6, 0.8, 1.5, -0.4]) * np.sin(1.7 * t)

    def rate(t):
        return np.array([0.3, -0.6, 0.8, 1.5, -0.4]) * 1.7 * np.cos(1.7 * t)

    def acc(t):
        return -np.array([0.3, -0.6, 0.8, 1.5, -0.4]) * 1.7**2 * np.sin(1.7 * t)

    t0, eps = 0.4, 1e-4
    p = [np.array(com(path(t))).ravel() for t in (t0 - eps, t0, t0 + eps)]
    ma = (p[2] - 2 * p[1] + p[0]) / eps**2
    R = np.array(REACTION(path(t0), rate(t0), acc(t0), np.zeros((2, 5)))).ravel()
    assert np.allclose(R - [0.0, MODEL.weight], ma, rtol=1e-5, atol=1e-3)


def test_contact_forces_unload_the_foot():
    f = np.zeros((2, 5))
    f[:, 4] = [50.0, 300.0]  # hand pushes the body up and forward
    ft0, fn0 = np.array(REACTION(STANDING, np.zeros(5), np.zeros(5), f)).ravel()
    assert fn0 == pytest.approx(MODEL.weight - 300.0)
    assert ft0 == pytest.approx(-50.0)


def test_foot_bounds_signs():
    R = ca.SX.sym("R", 2)
    u1 = ca.SX.sym("u1")
    g = ca.Function("g", [R, u1], [foot.foot_constraints(MODEL, 1.0, R, u1)])
    fn0 = 500.0
    # CoP at the toe edge and at the heel edge are the limits; beyond them a bound is violated.
    assert np.array(g([0, fn0], MODEL.a0f * fn0)).ravel()[3] == pytest.approx(0.0)
    assert np.array(g([0, fn0], -MODEL.a0b * fn0)).ravel()[2] == pytest.approx(0.0)
    assert np.array(g([0, fn0], 1.01 * MODEL.a0f * fn0)).ravel()[3] < 0
    assert np.array(g([1.01 * fn0, fn0], 0.0)).ravel()[0] < 0
    assert np.array(g([-1.01 * fn0, fn0], 0.0)).ravel()[1] < 0
