"""The ``robot`` controller: its ankle limit against a hand computation, no ankle torque on
an unloaded sole, gains that do not depend on the plan's contact stiffness, the preflight,
and a short MuJoCo simulation end to end."""

import dataclasses

import numpy as np
import pytest

from getup.io.sims import read_simulation
from getup.sim.controllers import Tvlqr
from getup.sim.mujoco.engine import replay
from getup.sim.mujoco.loop import simulate
from getup.sim.plant import Plant
from getup.sim.robot import RobotController, RobotSettings, ankle_limits
from getup.sim.simulate import HOLD

A0F, A0B, H0 = 0.2, 0.058, 0.084


def test_ankle_limits_by_hand():
    s = RobotSettings(cop_margin=0.01, fn_on=50.0, friction=0.8)
    # 500 N, 20 N back: the centre of pressure within [-0.048, 0.19] m of the ankle
    lo, hi = ankle_limits(500.0, 20.0, A0F, A0B, H0, s)
    assert lo == pytest.approx(-0.048 * 500.0 + 0.084 * 20.0)     # -22.32 N m
    assert hi == pytest.approx(0.19 * 500.0 + 0.084 * 20.0)       # 96.68 N m
    # 25 N, half of fn_on: the interval scaled by 1/2; ft beyond 0.8 fn taken as 0.8 fn
    lo, hi = ankle_limits(25.0, 100.0, A0F, A0B, H0, s)
    assert lo == pytest.approx(0.5 * (-0.048 * 25.0 + 0.084 * 20.0))
    assert hi == pytest.approx(0.5 * (0.19 * 25.0 + 0.084 * 20.0))


@pytest.mark.parametrize("fn", [0.0, -30.0])
def test_an_unloaded_sole_gets_no_ankle_torque(fn):
    assert ankle_limits(fn, 12.0, A0F, A0B, H0) == (0.0, 0.0)


def _build(setting, kappa_factor, kind=RobotController, **options):
    cp = dataclasses.replace(setting.contact, kappa=setting.contact.kappa * kappa_factor)
    plant = Plant(setting.model, cp, setting.dt, setting.method, setting.functions)
    times = np.arange(round((setting.ref.T + HOLD) / setting.dt)) * setting.dt
    return kind(setting.ref, plant, times, setting.u_max, **options)


@pytest.fixture(scope="module")
def robot(setting):
    return _build(setting, 1.0)


def test_gains_do_not_depend_on_the_penalty_stiffness(setting, robot):
    other = _build(setting, 4.0)
    assert np.array_equal(robot.K, other.K)
    # the LQR of tvlqr / qp, built the same way, does change with kappa
    assert not np.allclose(_build(setting, 1.0, Tvlqr).K, _build(setting, 4.0, Tvlqr).K)


def test_the_gains_follow_the_controllers_own_law(setting, robot):
    # its own stiffness (a setting, not the plan's) shapes the gains, and a shared cache
    # keeps the gains of the two laws apart
    cache = {}
    stiff = _build(setting, 1.0, robot_settings=RobotSettings(kappa=3.0e4), cache=cache)
    again = _build(setting, 1.0, cache=cache)
    assert not np.allclose(stiff.K, robot.K)
    assert np.array_equal(again.K, robot.K) and len(cache) == 2


def test_the_controller_gives_no_ankle_torque_when_the_sole_unloads(robot):
    k = 400
    x = robot.x_ref[k] + np.r_[0.05, -0.03, 0.02, 0.0, 0.01, 0.5, 0.0, -0.2, 0.0, 0.0]
    assert robot(k, x, np.array([3.0, 0.0]))[0] == 0.0
    u = robot(k, x, np.array([0.0, 600.0]))
    assert -A0B * 600.0 < u[0] < A0F * 600.0 and u[0] != 0.0


def test_preflight_compares_the_measured_load_with_the_plans(setting, robot):
    fn_plan = robot.nominal.step(robot.x_ref[0], robot.u_ff[0], robot.nominal.guess())
    fn_plan = float(fn_plan.reaction[1])
    assert robot.preflight(np.array([0.0, fn_plan]))["ok"]
    rep = robot.preflight(np.array([0.0, fn_plan - 0.3 * setting.model.weight]))
    assert not rep["ok"] and "against the plan's" in rep["detail"]
    assert not robot.preflight(None)["ok"]


def test_a_short_mujoco_simulation_end_to_end(small_run, setting):
    summary = simulate(small_run, "robot", label="mj-robot", setting=setting)
    on_disk, arrays = read_simulation(small_run / "sim" / "mj-robot")
    ctrl = on_disk["controller"]
    assert ctrl["kind"] == "robot" and summary["controller"] == ctrl
    assert ctrl["sensors"]["joint_state"] == "encoders" and ctrl["sensors"]["foot"] == "ankle"
    assert ctrl["preflight"]["fn_measured"] > 0 and isinstance(ctrl["preflight"]["ok"], bool)
    assert ctrl["gain_max"]["angle"] > 0 and len(arrays["u"]) > 0
    # a MuJoCo summary names the success rules it broke, as getup's does (the CLI prints them)
    assert on_disk["success"] == (on_disk["fall"] is None and not on_disk["failed_rules"])
    plant = on_disk["plant"]
    qpos, qvel = replay((small_run / "sim" / "mj-robot" / "model.xml").read_text(),
                        arrays["mj_qpos"][0], arrays["mj_qvel"][0], arrays["u"], plant["dt"],
                        plant["substeps"])
    assert np.array_equal(qpos, arrays["mj_qpos"]) and np.array_equal(qvel, arrays["mj_qvel"])


def test_the_rates_pass_a_first_order_low_pass(robot):
    tau, dt = robot.settings.rate_filter, robot.nominal.dt
    robot.rates = None
    x0, x1 = np.zeros(10), np.r_[np.zeros(5), np.ones(5)]
    assert np.array_equal(robot.filtered(x0), x0)       # the first measurement starts it
    np.testing.assert_allclose(robot.filtered(x1)[5:], dt / (tau + dt))
    assert np.array_equal(robot.filtered(x1)[:5], x1[:5])  # the angles as measured


def test_the_integral_term_learns_a_steady_error_within_its_bound(robot):
    s, dt, k = robot.settings, robot.nominal.dt, 300
    robot.u_int, robot.rates = np.zeros(5), None
    x = robot.x_ref[k].copy()
    x[2] += 0.1                                   # the knee 0.1 rad past its reference
    u0 = robot(k, x, np.array([0.0, 600.0]))
    np.testing.assert_allclose(robot.u_int, [0, 0, -s.integral * dt * 0.1, 0, 0])
    for _ in range(int(2 * s.integral_max / (s.integral * dt * 0.1))):  # past the bound
        robot(k, x, np.array([0.0, 600.0]))
    assert robot.u_int[2] == -s.integral_max
    u = robot(k, x, np.array([0.0, 600.0]))
    assert u[2] == pytest.approx(u0[2] + s.integral * dt * 0.1 - s.integral_max)
