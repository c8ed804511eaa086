"""The contact law (eqs. 3-4), its derivatives, and the contact-point kinematics."""

import math

import casadi as ca
import numpy as np
import pytest

from getup.model import contact, kinematics
from getup.model.params import load_contact, load_model

MODEL = load_model()
NOMINAL = load_contact("nominal")
RELAXED = load_contact("relaxed")

y = ca.SX.sym("y")
xd = ca.SX.sym("xd")
FN = ca.Function("fn", [y], [contact.normal_force(y, NOMINAL)])
DFN = ca.Function("dfn", [y], [ca.jacobian(contact.normal_force(y, NOMINAL), y)])
D2FN = ca.Function("d2fn", [y], [ca.hessian(contact.normal_force(y, NOMINAL), y)[0]])
FT = ca.Function("ft", [y, xd], [contact.tangential_force(y, xd, NOMINAL)])


def test_normal_force_values_of_the_paper():
    assert float(FN(0.0)) == pytest.approx(200.0, rel=1e-12)
    assert float(FN(-0.007)) == pytest.approx(724.0, abs=1.0)
    assert float(FN(0.010)) == pytest.approx(8.9, abs=0.05)
    # The body weight is carried at 6.7 mm of penetration.
    weight = MODEL.weight
    y_w = float(ca.rootfinder("r", "newton", ca.Function("g", [y], [FN(y) - weight]))(-0.005))
    assert y_w == pytest.approx(-0.0067, abs=0.00005)


def test_normal_force_tends_to_linear_spring():
    # Deep inside, the stiffness is -kappa; far above, the force vanishes.
    assert float(DFN(-0.1)) == pytest.approx(-NOMINAL.kappa, rel=1e-9)
    assert float(FN(0.2)) < 1e-20


def test_friction_reaches_tanh_one_at_reference_velocity():
    ratio = -float(FT(-0.003, NOMINAL.xdot_hat)) / float(FN(-0.003))
    assert ratio == pytest.approx(math.tanh(1.0), rel=1e-12)
    assert ratio == pytest.approx(0.76, abs=0.005)
    backwards = float(FT(-0.003, -NOMINAL.xdot_hat))
    assert backwards == pytest.approx(-float(FT(-0.003, NOMINAL.xdot_hat)))


@pytest.mark.parametrize("y0", [-0.02, -0.0067, -0.001, 0.0, 0.002, 0.01])
def test_derivative_matches_finite_differences(y0):
    eps = 1e-7
    fd = (float(FN(y0 + eps)) - float(FN(y0 - eps))) / (2 * eps)
    assert float(DFN(y0)) == pytest.approx(fd, rel=1e-6, abs=1e-6)
    fd2 = (float(DFN(y0 + eps)) - float(DFN(y0 - eps))) / (2 * eps)
    assert float(D2FN(y0)) == pytest.approx(fd2, rel=1e-5, abs=1e-3)


@pytest.mark.parametrize("cp", [NOMINAL, RELAXED])
@pytest.mark.parametrize("y0", [-100.0, -1.0, 1.0, 100.0])
def test_no_overflow_far_from_the_ground(cp, y0):
    yy = ca.SX.sym("y")
    fn = contact.normal_force(yy, cp)
    f = ca.Function("f", [yy], [fn, ca.jacobian(fn, yy), ca.hessian(fn, yy)[0]])
    values = [float(v) for v in f(y0)]
    assert all(math.isfinite(v) for v in values)
    if y0 < 0:
        # Deep penetration: the linear spring -kappa y (the f0 offset is below 1e-6 of it).
        assert values[0] == pytest.approx(-cp.kappa * y0, rel=1e-6)
        assert values[1] == pytest.approx(-cp.kappa, rel=1e-9)
    else:
        assert 0.0 <= values[0] < 1e-40


def test_contact_jacobians_match_finite_differences():
    q = ca.SX.sym("q", 5)
    P = ca.Function("P", [q], [kinematics.joint_positions(MODEL, q)])
    J = ca.Function("J", [q], kinematics.contact_jacobians(MODEL, q))
    rng = np.random.default_rng(1)
    for _ in range(5):
        q0 = rng.uniform(-np.pi, np.pi, 5)
        Js = [np.array(j) for j in J(q0)]
        for r in range(5):
            dq = np.zeros(5)
            dq[r] = 1e-6
            dP = (np.array(P(q0 + dq)) - np.array(P(q0 - dq))) / 2e-6
            for i in range(5):
                assert np.allclose(Js[i][:, r], dP[:, i + 1], atol=1e-8)


def test_contact_velocity_is_jacobian_times_rate():
    q, qd = ca.SX.sym("q", 5), ca.SX.sym("qd", 5)
    V = ca.Function("V", [q, qd], [kinematics.contact_velocities(MODEL, q, qd)])
    J = ca.Function("J", [q], kinematics.contact_jacobians(MODEL, q))
    q0, qd0 = np.array([0.3, 1.0, -0.5, -2.0, 0.7]), np.array([0.5, -1.0, 2.0, 0.3, -0.8])
    v = np.array(V(q0, qd0))
    for i, Ji in enumerate(J(q0)):
        assert np.allclose(v[:, i], np.array(Ji) @ qd0, atol=1e-12)


def test_generalized_force_compressed_equals_jacobian_transpose():
    q, f = ca.SX.sym("q", 5), ca.SX.sym("f", 2, 5)
    from getup.model.dynamics import rcumsum

    comp = ca.Function("c", [q, f], [rcumsum(contact.generalized_force_abs(MODEL, q, f))])
    ref = ca.Function("r", [q, f], [contact.generalized_force_reference(MODEL, q, f)])
    rng = np.random.default_rng(2)
    for _ in range(5):
        q0, f0 = rng.uniform(-3, 3, 5), rng.uniform(-500, 500, (2, 5))
        assert np.allclose(np.array(comp(q0, f0)), np.array(ref(q0, f0)), atol=1e-10)


def test_inactive_contacts_carry_no_force():
    q, qd = ca.SX.sym("q", 5), ca.SX.sym("qd", 5)
    f = ca.Function("f", [q, qd], [contact.contact_forces(MODEL, NOMINAL, q, qd, (1, 5))])
    # Lying flat along the ground: every joint is at y = h0 > 0 ... put O0 height aside:
    # rotate everything down so all joints penetrate, then only 1 and 5 may push.
    values = np.array(f(np.array([-0.3, 0.0, 0.0, 0.0, 0.0]), np.zeros(5)))
    assert np.all(values[:, [1, 2, 3]] == 0.0)
    assert np.all(values[1, [0, 4]] > 0.0)


def test_kinematics_function_standing_pose():
    kin = kinematics.kinematics_function(MODEL)
    standing = np.array([np.pi / 2, 0.0, 0.0, -np.pi, 0.0])  # upright, arms hanging
    out = kin(q=standing, qd=np.array([1.0, 0.0, 0.0, 0.0, 0.0]))
    a = MODEL.a
    y = np.array(out["y"]).ravel()
    shoulder = MODEL.h0 + a[0] + a[1] + a[2]
    assert np.allclose(y, [MODEL.h0 + a[0], MODEL.h0 + a[0] + a[1], shoulder,
                           shoulder - a[3], shoulder - a[3] - a[4]], atol=1e-12)
    # Tipping about the ankle at 1 rad/s moves each point backwards at its height above O0.
    assert np.allclose(np.array(out["xdot"]).ravel(), -(y - MODEL.h0), atol=1e-12)
    com = np.array(out["com"])
    assert np.allclose(com[0], 0.0, atol=1e-12)
    assert com[1, 0] == pytest.approx(MODEL.h0 + a[0] - MODEL.c[0])
