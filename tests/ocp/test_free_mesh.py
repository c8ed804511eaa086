"""The free-mesh stage: the uniform problem at h_k = h, exact derivatives, warped time."""

import casadi as ca
import numpy as np
import pytest

from getup.io.task import load_task
from getup.model.params import load_contact, load_model
from getup.ocp.free_mesh import FreeMeshProblem
from getup.ocp.problem import Problem
from getup.ocp.stage import Formulation, static_torques

MODEL = load_model()
NOMINAL = load_contact("nominal")


def problems(forces="A", N=8):
    task = load_task("T1")
    F = tuple(task.active_contacts)
    u0 = tuple(static_torques(MODEL, NOMINAL, F, np.asarray(task.q_start)))
    form = Formulation(forces, F, True, N, NOMINAL, u0)
    return Problem(MODEL, task, form), FreeMeshProblem(MODEL, task, form, h_ratio=2.0)


@pytest.mark.parametrize("forces", ["A", "E"])
def test_uniform_mesh_reproduces_the_uniform_problem(forces):
    P, F = problems(forces)
    x = np.random.default_rng(0).uniform(-1, 1, P.n_variables)
    tr = P.trajectory(x)
    xf = F.pack(tr["q"], tr["qd"], tr["u"], tr["fc"])
    fP = ca.Function("f", [P.nlp["x"]], [P.nlp["f"], P.nlp["g"]])(x)
    fF = ca.Function("f", [F.nlp["x"]], [F.nlp["f"], F.nlp["g"]])(xf)
    np.testing.assert_allclose(float(fF[0]), float(fP[0]), rtol=1e-13)
    np.testing.assert_allclose(np.array(fF[1]).ravel()[:-1], np.array(fP[1]).ravel(),
                               rtol=1e-12, atol=1e-12)
    assert float(fF[1][-1]) == pytest.approx(1.0)  # sum h / T


def test_free_mesh_derivatives_match_finite_differences():
    _, F = problems("A")
    s = ca.nlpsol("s", "ipopt", F.nlp, {"expand": False, **F.functions})
    p = ca.DM(0, 1)
    rng = np.random.default_rng(1)
    x = rng.uniform(-0.5, 0.5, F.n_variables)
    off = F.layout.offsets["h"]
    x[off:off + F.N] = rng.uniform(0.6, 1.6, F.N)  # a non-uniform mesh
    lam = rng.uniform(-1, 1, F.n_constraints)

    def g(v):
        return np.array(s.get_function("nlp_g")(v, p)).ravel()

    def J(v):
        return np.array(ca.densify(s.get_function("nlp_jac_g")(v, p)[1]))

    def grad_lag(v):
        return np.array(s.get_function("nlp_grad_f")(v, p)[1]).ravel() + J(v).T @ lam

    J0 = J(x)
    H = np.array(ca.densify(s.get_function("nlp_hess_l")(x, p, 1.0, lam)))
    H = np.triu(H) + np.triu(H, 1).T
    cols = np.r_[rng.choice(off, 12, replace=False), np.arange(off, off + F.N)]
    eps = 1e-6
    for i in cols:
        e = np.zeros_like(x)
        e[i] = eps
        np.testing.assert_allclose((g(x + e) - g(x - e)) / (2 * eps), J0[:, i],
                                   rtol=1e-5, atol=1e-6 * max(1.0, np.abs(J0[:, i]).max()))
        np.testing.assert_allclose((grad_lag(x + e) - grad_lag(x - e)) / (2 * eps), H[:, i],
                                   rtol=1e-4, atol=1e-5 * max(1.0, np.abs(H[:, i]).max()))


def test_trajectory_time_is_the_mesh():
    _, F = problems("A")
    x = np.zeros(F.n_variables)
    off = F.layout.offsets["h"]
    x[off:off + F.N] = np.linspace(0.5, 1.5, F.N)
    tr = F.trajectory(x)
    h = F.task.T / F.N * np.linspace(0.5, 1.5, F.N)
    np.testing.assert_allclose(np.diff(tr["t"]), h, rtol=1e-12)
    assert tr["t"][-1] == pytest.approx(F.task.T)
    lo, hi = F.lbx[off:off + F.N], F.ubx[off:off + F.N]
    assert np.allclose(lo, 0.5) and np.allclose(hi, 2.0)


def test_free_mesh_trajectory_reads_the_stage_functions_own_outputs():
    _, F = problems("A")
    x = np.random.default_rng(4).uniform(0.5, 1.5, F.n_variables)  # h_k around the nominal
    out = F.stage.map(F.N)(**F.stage_args(x))
    tr = F.trajectory(x)
    assert np.array_equal(tr["foot"][:, :2], np.array(out["reaction"]).T)
    assert np.all(np.diff(tr["t"]) > 0)
