"""The simulation plant: integrator order and energy, rest on contacts, linearisation."""

import numpy as np
import pytest

from getup.io.task import load_task
from getup.model.balance import balance
from getup.model.params import load_contact, load_model
from getup.sim.plant import NP, Param, Plant, build_functions, param_vector

MODEL, CP = load_model(), load_contact("nominal")
UPRIGHT = np.array([1.45, 0.1, -0.05, -2.9, 0.3])  # standing, all joints 0.5 m or more up


@pytest.fixture(scope="module")
def functions():
    return {m: build_functions(MODEL, m) for m in ("euler", "radau2")}


def _energy(q, qd, u):
    """K + V - u.q: conserved for constant torques and no contact force."""
    import casadi as ca

    from getup.model.dynamics import energy_function

    K, V = (float(v) for v in energy_function(MODEL)(q, qd))
    return K + V - float(np.dot(u, q)), ca


def _swing(functions, method, dt, T=0.2):
    u = np.array([30.0, -10.0, 5.0, 2.0, 1.0])
    plant = Plant(MODEL, CP, dt, method, functions[method])
    x, z = np.r_[UPRIGHT, 0.3, -0.2, 0.1, 0.5, -0.4], plant.guess()
    for _ in range(round(T / dt)):
        st = plant.step(x, u, z)
        x, z = st.x1, st.z
        assert np.max(st.fc[:, 1]) < 1e-6  # the contacts stay off: a free pendulum
    return x, u


@pytest.mark.parametrize("method, order", [("euler", 1), ("radau2", 3)])
def test_integrator_order(functions, method, order):
    ref, _ = _swing(functions, "radau2", 0.2 / 256)
    e1 = np.max(np.abs(_swing(functions, method, 0.2 / 16)[0] - ref))
    e2 = np.max(np.abs(_swing(functions, method, 0.2 / 32)[0] - ref))
    assert np.log2(e1 / e2) == pytest.approx(order, abs=0.4)


def test_energy_radau_conserves_euler_dissipates(functions):
    x0 = np.r_[UPRIGHT, 0.3, -0.2, 0.1, 0.5, -0.4]
    u = np.array([30.0, -10.0, 5.0, 2.0, 1.0])
    H0 = _energy(x0[:5], x0[5:], u)[0]
    drift = {}
    for method in ("euler", "radau2"):
        x, _ = _swing(functions, method, 0.005)
        drift[method] = _energy(x[:5], x[5:], u)[0] - H0
    assert abs(drift["radau2"]) < 1e-3 * abs(H0)
    assert drift["euler"] < 0 and abs(drift["euler"]) > 10 * abs(drift["radau2"])


def test_rests_on_its_contacts(functions):
    """T1's start pose with its holding torques stays put under the plant's five contacts."""
    task = load_task("T1")
    q0 = np.asarray(task.q_start)
    u = balance(MODEL, CP, task.active_contacts, q0).u
    plant = Plant(MODEL, CP, 0.005, "radau2", functions["radau2"])
    x, z = np.r_[q0, np.zeros(5)], plant.guess()
    for _ in range(100):
        st = plant.step(x, u, z)
        x, z = st.x1, st.z
    assert np.max(np.abs(x[:5] - q0)) < 2e-3
    assert np.max(np.abs(x[5:])) < 1e-2


@pytest.mark.parametrize("method, dt", [("euler", 0.001), ("radau2", 0.005)])
def test_linearisation_matches_finite_differences(functions, method, dt):
    """(Implicit Euler's Newton does not converge from this state at 5 ms: see README.)"""
    task = load_task("T1")
    plant = Plant(MODEL, CP, dt, method, functions[method])
    x = np.r_[task.q_start, 0.2, -0.1, 0.3, 0.1, -0.2]
    u = balance(MODEL, CP, task.active_contacts, np.asarray(task.q_start)).u + 3.0
    st, A, B, Fx, Fu = plant.linearise(x, u, plant.guess())
    assert st.residual < 1e-9
    eps = 1e-6
    for i in range(10):
        d = np.zeros(10)
        d[i] = eps
        hi, lo = plant.step(x + d, u, st.z), plant.step(x - d, u, st.z)
        np.testing.assert_allclose(A[:, i], (hi.x1 - lo.x1) / (2 * eps), atol=1e-5, rtol=1e-4)
        np.testing.assert_allclose(Fx[:, i], (hi.reaction - lo.reaction) / (2 * eps),
                                   atol=1e-3 * max(1.0, np.abs(Fx).max()), rtol=1e-4)
    for j in range(5):
        d = np.zeros(5)
        d[j] = eps
        hi, lo = plant.step(x, u + d, st.z), plant.step(x, u - d, st.z)
        np.testing.assert_allclose(B[:, j], (hi.x1 - lo.x1) / (2 * eps), atol=1e-7, rtol=1e-4)
        np.testing.assert_allclose(Fu[:, j], (hi.reaction - lo.reaction) / (2 * eps),
                                   atol=1e-5, rtol=1e-4)


def test_the_parameter_vector_is_laid_out_as_param_names_it():
    p = param_vector(MODEL, CP)
    assert p.shape == (NP,) and NP == Param.SIZE == Param.DT
    assert tuple(p[Param.M]) == MODEL.m and tuple(p[Param.INERTIA]) == MODEL.I
    assert (p[Param.KAPPA], p[Param.F0], p[Param.XDOT_HAT], p[Param.MU]) == (
        CP.kappa, CP.f0, CP.xdot_hat, CP.mu)
    plant = Plant(MODEL, CP, 0.004, "euler", jit=False)
    assert plant.params()[Param.DT] == 0.004 and len(plant.params()) == NP + 1
