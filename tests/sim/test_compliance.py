"""The qp controller's contact compliance: the stiffness filter and the reference shift."""

import math

import numpy as np

from getup.io.task import load_task
from getup.model.params import load_contact, load_model
from getup.sim.compliance import ComplianceSettings, ContactShift, StiffnessFilter, shift_function

MODEL, CP = load_model(), load_contact("nominal")


def test_filter_learns_stiffness_and_bias():
    """With a contact loaded on and off, the filter separates theta (seen only while the
    contact is loaded) from the bias (seen always)."""
    theta_true, bias_true = math.log(3.0), 25.0
    f = StiffnessFilter(ComplianceSettings())

    def fn0(theta, loaded):  # a foot reaction that falls as the contact stiffens
        return 500.0 - (150.0 * math.exp(theta) if loaded else 0.0)

    for k in range(400):
        loaded = (k // 50) % 2 == 0
        h = -150.0 * math.exp(f.theta) if loaded else 0.0
        f.update(fn0(theta_true, loaded) + bias_true - fn0(f.theta, loaded), h)
    assert abs(f.theta - theta_true) < 0.03
    assert abs(f.bias - bias_true) < 2.0


def test_filter_keeps_prior_when_nothing_is_loaded():
    f = StiffnessFilter(ComplianceSettings())
    for _ in range(200):
        f.update(30.0, 0.0)  # a constant fn0 error with no loaded contact: all bias
    assert f.theta == 0.0
    assert abs(f.bias - 30.0) < 1.0


def test_shift_restores_planned_forces_under_another_stiffness():
    """At T1's start pose (knee, elbow and hand loaded) the shifted pose carries under
    kappa x s the forces the plan's pose carries under kappa, within 3 %."""
    q0 = np.asarray(load_task("T1").q_start)
    x_ref = np.r_[q0, np.zeros(5)]
    f = shift_function(MODEL, CP)
    fn_ref = np.asarray(f(q0, np.zeros(5))[3]).ravel()
    loaded = fn_ref > 20.0
    assert loaded.sum() >= 2
    shift = ContactShift(MODEL, CP, ComplianceSettings(max_shift=0.05))
    for s in (0.5, 2.0, 4.0):
        dx = shift(x_ref, math.log(s))
        stiff = CP.__class__(kappa=s * CP.kappa, f0=CP.f0, xdot_hat=CP.xdot_hat, mu=CP.mu)
        fn = np.asarray(shift_function(MODEL, stiff)(q0 + dx[:5], np.zeros(5))[3]).ravel()
        assert np.allclose(fn[loaded], fn_ref[loaded], rtol=0.03)
        assert np.max(np.abs(dx[:5])) < 0.05
    assert not np.any(shift(x_ref, 0.0))
