"""The optimal control problem: variable counts, assembled derivatives, layout round trip."""

import casadi as ca
import numpy as np
import pytest

from getup.io.task import load_task
from getup.model.params import load_contact, load_model
from getup.ocp.problem import Problem
from getup.ocp.stage import Formulation, static_torques

MODEL = load_model()
NOMINAL = load_contact("nominal")


def problem(task="T1", forces="A", active_contacts=(1, 2, 3, 4, 5), dynamic=True, N=100,
            cp=NOMINAL):
    t = load_task(task)
    u0 = tuple(static_torques(MODEL, NOMINAL, active_contacts, np.asarray(t.q_start)))
    return Problem(MODEL, t, Formulation(forces, active_contacts, dynamic, N, cp, u0))


def test_variable_counts_match_the_paper():
    # m = 2n(N+1) + nN + 2|F|N - 3n - 2n with n = 5, N = 100 (paper Sec. II-G).
    assert problem(forces="E").n_variables == 1485
    assert problem(forces="A").n_variables == 2485
    assert problem(forces="A", active_contacts=(1, 4, 5)).n_variables == 1485 + 600


@pytest.mark.parametrize(("forces", "active_contacts", "dynamic"),
                         [("A", (1, 4, 5), True), ("E", (1, 2, 3, 4, 5), True),
                          ("A", (2, 5), False)])
def test_assembled_derivatives_equal_automatic_differentiation(forces, active_contacts, dynamic):
    P = problem(forces=forces, active_contacts=active_contacts, dynamic=dynamic, N=6)
    x, f, g = P.nlp["x"], P.nlp["f"], P.nlp["g"]
    lam_f, lam_g = ca.MX.sym("lf"), ca.MX.sym("lg", g.shape[0])
    lag = lam_f * f + ca.dot(lam_g, g)
    ad = ca.Function("ad", [x, lam_f, lam_g],
                     [ca.jacobian(g, x), ca.triu(ca.hessian(lag, x)[0])])
    rng = np.random.default_rng(3)
    x0 = rng.uniform(-1, 1, P.n_variables)
    lf0, lg0 = 0.7, rng.uniform(-2, 2, g.shape[0])
    J_ad, H_ad = (np.array(ca.densify(v)) for v in ad(x0, lf0, lg0))
    _, J = P.functions["jac_g"](x0, ca.DM(0, 1))
    H = P.functions["hess_lag"](x0, ca.DM(0, 1), lf0, lg0)
    assert np.allclose(np.array(ca.densify(J)), J_ad, atol=1e-9, rtol=1e-9)
    assert np.allclose(np.array(ca.densify(H)), H_ad, atol=1e-8, rtol=1e-9)


def test_jacobian_matches_finite_differences():
    P = problem(forces="A", active_contacts=(1, 4, 5), N=5)
    gfun = ca.Function("g", [P.nlp["x"]], [P.nlp["g"]])
    rng = np.random.default_rng(4)
    x0 = rng.uniform(-0.5, 0.5, P.n_variables)
    _, J = P.functions["jac_g"](x0, ca.DM(0, 1))
    J = np.array(ca.densify(J))
    for j in rng.choice(P.n_variables, 12, replace=False):
        e = np.zeros(P.n_variables)
        e[j] = 1e-6
        fd = (np.array(gfun(x0 + e)) - np.array(gfun(x0 - e))).ravel() / 2e-6
        assert np.allclose(J[:, j], fd, atol=1e-4 * (1 + np.abs(fd).max()))


def test_hessian_matches_finite_differences_of_the_lagrangian_gradient():
    P = problem(forces="A", active_contacts=(1, 4, 5), N=5)
    x = P.nlp["x"]
    lf0, lg0 = 0.7, np.random.default_rng(6).uniform(-2, 2, P.nlp["g"].shape[0])
    # The gradient of lam_f f + lam_g^T g from the assembled Jacobian and CasADi's grad f.
    grad_f = ca.Function("gf", [x], [ca.gradient(P.nlp["f"], x)])

    def grad_lag(x0):
        _, J = P.functions["jac_g"](x0, ca.DM(0, 1))
        return lf0 * np.array(grad_f(x0)).ravel() + np.array(ca.densify(J)).T @ lg0

    rng = np.random.default_rng(7)
    x0 = rng.uniform(-0.5, 0.5, P.n_variables)
    H = np.array(ca.densify(P.functions["hess_lag"](x0, ca.DM(0, 1), lf0, lg0)))
    H = H + np.triu(H, 1).T  # the assembled Hessian is the upper triangle
    for _ in range(6):
        v = rng.normal(size=P.n_variables)
        fd = (grad_lag(x0 + 1e-6 * v) - grad_lag(x0 - 1e-6 * v)) / 2e-6
        assert np.allclose(H @ v, fd, atol=1e-4 * (1 + np.abs(fd).max()))


def test_pack_and_trajectory_round_trip():
    P = problem(forces="A", active_contacts=(1, 4, 5), N=8)
    rng = np.random.default_rng(5)
    x0 = rng.uniform(-1, 1, P.n_variables)
    tr = P.trajectory(x0)
    assert tr["q"].shape == (9, 5) and tr["u"].shape == (8, 5) and tr["fc"].shape == (8, 5, 2)
    assert np.allclose(tr["q"][0], load_task("T1").q_start)
    assert np.all(tr["qd"][[0, 7, 8]] == 0.0)
    assert np.allclose(P.pack(tr["q"], tr["qd"], tr["u"], tr["fc"]), x0)
    assert np.all(tr["fc"][:, [1, 2], :] == 0.0)  # hip and shoulder are not modelled


def test_goal_box_and_joint_bounds():
    P = problem(N=10)
    lo = P.layout.split(P.lbx)["q"]
    hi = P.layout.split(P.ubx)["q"]
    task = load_task("T1")
    goal, tol, b = np.asarray(task.q_goal), task.goal_tol, task.bounds
    assert np.allclose(hi[:, -1], np.minimum(goal + tol, b.q_max))
    assert np.allclose(lo[:, -1], np.maximum(goal - tol, b.q_min))
    assert np.all(hi[:, -1] - lo[:, -1] <= 2 * tol + 1e-12)
    assert np.all(lo[:, 1:-1] == np.asarray(b.q_min)[:, None])
    assert np.all(hi[:, 1:-1] == np.asarray(b.q_max)[:, None])


@pytest.mark.parametrize(("forces", "active_contacts", "dynamic"),
                         [("A", (1, 4, 5), True), ("E", (1, 2, 3, 4, 5), True),
                          ("E", (2, 5), False)])
def test_trajectory_reads_the_stage_functions_own_reaction_and_forces(forces, active_contacts,
                                                                       dynamic):
    # trajectory() uses the small read-back Function: bitwise the stage's outputs.
    P = problem(forces=forces, active_contacts=active_contacts, dynamic=dynamic, N=8,
                cp=load_contact("relaxed") if forces == "E" else NOMINAL)
    x = np.random.default_rng(7).uniform(-1, 1, P.n_variables)
    out = P.stage.map(P.N)(**P.stage_args(x))
    tr = P.trajectory(x)
    fc = np.array(out["contact_forces"]).reshape(2, 5, P.N, order="F").transpose(2, 1, 0)
    assert np.array_equal(tr["fc"], fc)
    assert np.array_equal(tr["foot"][:, :2], np.array(out["reaction"]).T)


def test_numeric_selection_equals_the_jacobian_of_the_stage_inputs():
    P = problem(forces="A", active_contacts=(1, 4, 5), N=8)
    x = ca.SX.sym("x", P.n_variables)
    Z = P.stage_inputs(x)
    M = ca.Function("M", [x], [ca.jacobian(ca.vec(Z), x)])(np.zeros(P.n_variables))
    rows, cols = (np.asarray(v) for v in M.sparsity().get_triplet())
    select, scale = np.full(Z.numel(), -1), np.zeros(Z.numel())
    select[rows], scale[rows] = cols, np.array(M.nonzeros())
    got_select, got_scale = P._selection()
    assert np.array_equal(got_select, select.reshape(Z.shape, order="F"))
    assert np.array_equal(got_scale, scale.reshape(Z.shape, order="F"))
    assert (got_select >= 0).sum() > 0 and (got_select < 0).sum() > 0
