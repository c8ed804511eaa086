"""The checker's own physics: Pinocchio's RNEA, the joint-1 reaction, the contact law of
docs/conventions.md, margins.

Everything here is computed against closed forms or finite differences written in the test,
with the checker's modules only (never the planner's), so a slip in the checker shows.
"""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

from getup.check import CheckResult, check_run
from getup.check.body import PinocchioBody
from getup.check.contact_law import normal_force, softplus, tangential_force
from getup.check.summary import Body, Law
from getup.io.runs import read_run

BODY = Body(a=(0.473, 0.422, 0.532, 0.282, 0.355), c=(0.208, 0.173, 0.179, 0.119, 0.174),
            m=(6.32, 20.7, 36.8, 3.96, 3.26), I=(0.0855, 0.399, 1.92, 0.0227, 0.0434),
            h0=0.08, a0f=0.2, a0b=0.058, g=9.81)
NOMINAL = Law(kappa=1e5, f0=200.0, xdot_hat=0.02, mu=1.0)
RNG = np.random.default_rng(7)


def _points(body: Body, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """O0..O5 (6, 2) and COM_1..5 (5, 2), m, by the formulas of docs/conventions.md (the
    test's own kinematics)."""
    theta = np.cumsum(q)
    e = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    O = np.zeros((6, 2))
    O[0] = (0.0, body.h0)
    for i in range(5):
        O[i + 1] = O[i] + body.a[i] * e[i]
    com = O[:5] + (np.asarray(body.a) - np.asarray(body.c))[:, None] * e
    return O, com


def _energy(body: Body, q: np.ndarray, qd: np.ndarray) -> float:
    """The Lagrangian K - V, J, with the COM velocities differentiated by hand."""
    theta, w = np.cumsum(q), np.cumsum(qd)
    n = np.stack([-np.sin(theta), np.cos(theta)], axis=1) * w[:, None]  # d e_i / dt
    lever = np.asarray(body.a) - np.asarray(body.c)
    v = np.array([np.asarray(body.a[:i]) @ n[:i] + lever[i] * n[i] for i in range(5)])
    K = 0.5 * np.sum(np.asarray(body.m) * np.sum(v * v, axis=1))
    K += 0.5 * np.sum(np.asarray(body.I) * np.cumsum(qd) ** 2)
    V = body.g * np.sum(np.asarray(body.m) * _points(body, q)[1][:, 1])
    return K - V


def _lagrange_torques(body: Body, q, qd, qdd) -> np.ndarray:
    """d/dt dL/dqd - dL/dq by finite differences of :func:`_energy` (no fc)."""
    e, E = 1e-3, np.eye(5)

    def p(qq, vv):  # dL/dqd, exact for a quadratic in qd up to round-off
        return np.array([(_energy(body, qq, vv + e * E[j]) - _energy(body, qq, vv - e * E[j]))
                         / (2 * e) for j in range(5)])

    dt = 1e-4  # d/dt along q(t) = q + qd t + qdd t^2 / 2, qd(t) = qd + qdd t
    dp = (p(q + qd * dt + 0.5 * qdd * dt**2, qd + qdd * dt)
          - p(q - qd * dt + 0.5 * qdd * dt**2, qd - qdd * dt)) / (2 * dt)
    dL = np.array([(_energy(body, q + e * E[j], qd) - _energy(body, q - e * E[j], qd)) / (2 * e)
                   for j in range(5)])
    return dp - dL


def test_rnea_matches_finite_differences_of_an_independent_lagrangian():
    pb = PinocchioBody(BODY)
    for _ in range(3):
        q, qd, qdd = RNG.normal(size=5), RNG.normal(size=5), RNG.normal(size=5)
        ev = pb.evaluate(q[None], qd[None], qdd[None], np.zeros((1, 5, 2)))
        ref = _lagrange_torques(BODY, q, qd, qdd)
        assert np.allclose(ev.tau[0], ref, rtol=1e-5, atol=1e-4 * np.abs(ref).max())


def test_a_single_pendulum_has_its_closed_form_torque_and_reaction():
    """Links 2-5 nearly massless: link 1 alone, COM at a_1 - c_1 from the ankle."""
    tiny = dataclasses.replace(BODY, m=(BODY.m[0], 1e-12, 1e-12, 1e-12, 1e-12),
                               I=(BODY.I[0], 0.0, 0.0, 0.0, 0.0))
    pb = PinocchioBody(tiny)
    m, l, inertia, g = tiny.m[0], tiny.a[0] - tiny.c[0], tiny.I[0], tiny.g
    q = np.array([[0.3, 0.5, -0.2, 1.0, 0.4]])
    w, alpha = 1.7, -2.3
    qd, qdd = np.array([[w, 0, 0, 0, 0.0]]), np.array([[alpha, 0, 0, 0, 0.0]])
    ev = pb.evaluate(q, qd, qdd, np.zeros((1, 5, 2)))
    th = q[0, 0]
    assert ev.tau[0, 0] == pytest.approx((inertia + m * l**2) * alpha + m * g * l * np.cos(th),
                                         rel=1e-9)
    assert np.abs(ev.tau[0, 1:]).max() < 1e-9
    acc = l * alpha * np.array([-np.sin(th), np.cos(th)]) - l * w**2 * np.array(
        [np.cos(th), np.sin(th)])
    assert np.allclose(ev.reaction[0], m * acc + [0.0, m * g], rtol=1e-9)
    # the pseudo-static model: gravity only, whatever the rates
    st = pb.evaluate(q, qd, None, np.zeros((1, 5, 2)))
    assert st.tau[0, 0] == pytest.approx(m * g * l * np.cos(th), rel=1e-9)
    assert np.allclose(st.reaction[0], [0.0, m * g], rtol=1e-9)


def test_contact_forces_enter_as_jacobian_transposes_and_in_the_reaction():
    pb = PinocchioBody(BODY)
    q, qd, qdd = RNG.normal(size=(1, 5)), RNG.normal(size=(1, 5)), RNG.normal(size=(1, 5))
    fc = RNG.normal(size=(1, 5, 2)) * 100.0
    with_f = pb.evaluate(q, qd, qdd, fc)
    without = pb.evaluate(q, qd, qdd, np.zeros_like(fc))
    e = 1e-6
    J = np.stack([(_points(BODY, q[0] + e * d)[0][1:] - _points(BODY, q[0] - e * d)[0][1:])
                  / (2 * e) for d in np.eye(5)], axis=-1)  # (5 points, 2, 5 joints)
    JTf = np.einsum("pxj,px->j", J, fc[0])
    assert np.allclose(with_f.tau[0], without.tau[0] - JTf, atol=1e-6)
    assert np.allclose(with_f.reaction[0], without.reaction[0] - fc[0].sum(axis=0), atol=1e-9)
    # contact points and their velocities
    O = _points(BODY, q[0])[0]
    assert np.allclose(with_f.points[0], O, atol=1e-14)
    v = np.einsum("pxj,j->px", J, qd[0])
    assert np.allclose(with_f.velocity[0], v, atol=1e-7)


def test_the_reaction_is_the_rate_of_momentum_plus_weight_less_contacts():
    """(ft0, fn0) = sum m a_COM - sum fc + (0, M g), a_COM by differences in time."""
    pb = PinocchioBody(BODY)
    q, qd, qdd = RNG.normal(size=5), RNG.normal(size=5), RNG.normal(size=5)
    fc = RNG.normal(size=(1, 5, 2)) * 50.0
    dt = 1e-4

    def com(t):
        return _points(BODY, q + qd * t + 0.5 * qdd * t**2)[1]

    acc = (com(dt) - 2 * com(0.0) + com(-dt)) / dt**2
    expected = np.asarray(BODY.m) @ acc - fc[0].sum(axis=0) + [0.0, BODY.weight]
    ev = pb.evaluate(q[None], qd[None], qdd[None], fc)
    assert np.allclose(ev.reaction[0], expected, rtol=1e-5, atol=1e-3)


def test_the_contact_law_is_the_conventions_formula_and_never_overflows():
    assert normal_force(0.0, NOMINAL) == pytest.approx(NOMINAL.f0)  # log2(2) = 1
    assert normal_force(0.010, NOMINAL) == pytest.approx(8.9, abs=0.05)  # fn(+10 mm), conventions
    assert normal_force(-0.0067, NOMINAL) == pytest.approx(696.0, rel=0.01)  # the weight
    y = np.array([-5.0, -1.0, 1.0, 5.0])
    fn = normal_force(y, NOMINAL)
    assert np.all(np.isfinite(fn)) and fn[0] == pytest.approx(NOMINAL.kappa * 5.0, rel=1e-6)
    assert fn[3] == 0.0 or fn[3] < 1e-300
    assert np.allclose(softplus([-800.0, 0.0, 800.0]), [0.0, np.log(2.0), 800.0])
    # friction opposes sliding and reaches tanh(1) = 76 % of mu fn at xdot_hat
    ft = tangential_force(np.array([0.0, 0.0]), np.array([0.02, -0.02]), NOMINAL)
    assert ft == pytest.approx([-np.tanh(1.0) * 200.0, np.tanh(1.0) * 200.0])


def _rows(run) -> dict[str, CheckResult]:
    return {r.name: r for r in check_run(run)}


def _with_margins(run, **margins):
    summary = copy.deepcopy(run.summary)
    summary["margins"] = {"name": "test", "cop": "paper", "cop_margin": 0.0, "friction": 1.0,
                          "fn_min": 0.0, "clearance": 0.0, **margins}
    return dataclasses.replace(run, summary=summary)


def test_the_exact_centre_of_pressure_is_information_unless_margins_ask(solve_small):
    run = read_run(solve_small("T1", "A", "F+C", "2S", N=30)[1])
    rows = _rows(run)
    exact = rows["exact centre of pressure"]
    assert exact.info and exact.ok and "x_p in" in exact.line()
    assert exact.line().startswith("info")
    assert not rows["centre of pressure"].info
    # T1's solution puts x_p ahead of the toe (its ankle torque pushes on the heel less than
    # the friction moment h0 ft0 takes away): judged, the row fails
    assert not exact.within
    judged = _rows(_with_margins(run, cop="exact"))
    assert not judged["exact centre of pressure"].info
    assert not judged["exact centre of pressure"].ok
    assert judged["centre of pressure"].info and judged["centre of pressure"].ok
    # margins of zero on the paper's bound are the paper's problem
    assert all(r.ok for r in _rows(_with_margins(run)).values())


@pytest.mark.parametrize("margin, row", [
    ({"cop_margin": 0.01}, "centre of pressure"),   # u_1 / fn0 reaches the toe
    ({"friction": 0.5}, "friction cone"),
    ({"fn_min": 100.0}, "foot normal force (5a)"),
    ({"clearance": 0.5}, "non-penetration"),
])
def test_each_margin_is_judged(solve_small, margin, row):
    run = read_run(solve_small("T1", "A", "F+C", "2S", N=30)[1])
    assert _rows(run)[row].ok
    judged = _rows(_with_margins(run, **margin))[row]
    assert not judged.ok and "test" in judged.detail


def test_margins_are_judged_from_interval_1_as_they_are_planned():
    """The planner frees the margin rows on interval 0 (its torques hold the start pose and
    are fixed); the check judges interval 0 by the paper's rows and the rest by the margins."""
    from getup.check.rows import foot_rows
    from getup.check.summary import Margins

    n, fn0 = 6, 500.0
    margins = Margins(name="m", cop="exact", cop_margin=0.03, friction=0.7, fn_min=100.0,
                      clearance=0.0)
    reaction = np.tile([0.0, fn0], (n, 1))
    x_p = np.full(n, 0.10)

    def judged(x_p, reaction):
        rows = foot_rows(reaction, x_p * reaction[:, 1], BODY, NOMINAL, margins)
        return {name: worst <= 0.5 for name, worst, _unit, info, _d in rows if not info}

    assert all(judged(x_p, reaction).values())
    start = x_p.copy()
    start[0] = 0.18                  # inside the sole, not 3 cm inside the toe: interval 0
    loose = reaction.copy()
    loose[0] = [0.9 * 60.0, 60.0]    # 0.9 mu fn0 and fn0 < fn_min, also on interval 0
    assert all(judged(start, loose).values())
    later = x_p.copy()
    later[1] = 0.18
    assert not judged(later, reaction)["exact centre of pressure"]
    weak = reaction.copy()
    weak[1] = [0.9 * 60.0, 60.0]
    assert judged(x_p, weak) == {"friction cone": False,
                                 "foot normal force (5a)": False,
                                 "exact centre of pressure": True}
    off = x_p.copy()
    off[0] = 0.21                    # past the toe on interval 0: the paper's row fails
    assert not judged(off, reaction)["exact centre of pressure"]


def test_the_force_off_the_ground_sums_the_points_of_f_above_1_mm_over_the_weight():
    """A hand-made trace: three intervals, points 1 and 5 in F at heights chosen around
    1 mm; the row is the largest sum of fn over the points of F higher than 1 mm, / M g."""
    from types import SimpleNamespace

    from getup.check.rows import hover_rows

    y = np.zeros((3, 6, 2))
    y[:, 1, 1] = (0.0005, 0.002, 0.006)   # O1 in F: on, up, up
    y[:, 5, 1] = (0.003, 0.0009, 0.004)   # O5 in F: up, on, up
    y[:, 3, 1] = (0.5, 0.5, 0.5)          # O3 outside F: its force is not the plan's
    fc = np.zeros((3, 5, 2))
    fc[:, 0, 1] = (300.0, 120.0, 35.0)
    fc[:, 4, 1] = (80.0, 250.0, 60.0)
    fc[:, 2, 1] = 999.0
    weight = sum(BODY.m) * BODY.g
    sums = [80.0, 120.0, 95.0]  # by hand: interval 0 O5 only, 1 O1 only, 2 both
    (row,) = hover_rows(SimpleNamespace(points=y), fc, BODY, (1, 5))
    name, worst, unit, info, detail = row
    assert (name, unit, info) == ("force off the ground", "M g", True)
    assert worst == pytest.approx(max(sums) / weight)
    assert "interval 1" in detail and "point 1" in detail
    (row,) = hover_rows(SimpleNamespace(points=y), fc, BODY, (1,))
    assert row[1] == pytest.approx(120.0 / weight)


def test_the_check_reports_the_force_off_the_ground_as_information(solve_small):
    rows = _rows(read_run(solve_small("T1", "A", "F+C", "2S", N=30)[1]))
    assert rows["force off the ground"].info and rows["force off the ground"].unit == "M g"


def test_the_check_judges_the_centre_of_pressure_at_cop_load_of_the_load():
    """x_p = 0.12 m at fn0 = 200 N: 5 cm inside the toe (0.2 - 0.03 = 0.17) at the full load,
    but against half the load the moment 24 N m exceeds 0.17 x 100 N: the judged row fails
    by 7 N m (intervals 1..N-1; interval 0 is the paper's)."""
    from getup.check.rows import foot_rows
    from getup.check.summary import Margins

    reaction = np.tile([0.0, 200.0], (4, 1))
    u1 = np.full(4, 24.0)
    m = Margins(name="m", cop="exact", cop_margin=0.03, friction=1.0, fn_min=0.0,
                clearance=0.0)
    rows = {r[0]: r for r in foot_rows(reaction, u1, BODY, NOMINAL, m)}
    assert rows["exact centre of pressure"][1] <= 0.0
    half = dataclasses.replace(m, cop_load=0.5)
    rows = {r[0]: r for r in foot_rows(reaction, u1, BODY, NOMINAL, half)}
    assert rows["exact centre of pressure"][1] == pytest.approx(24.0 - 0.17 * 100.0)
    assert "at 0.5 fn0" in rows["exact centre of pressure"][4]
