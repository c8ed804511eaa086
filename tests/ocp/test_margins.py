"""Margin sets: loading, per-task overrides, and the paper's problem left unchanged."""

import numpy as np
import pytest

from getup.io.margins import load_margins
from getup.io.records import ConfigError
from getup.io.task import load_task
from getup.model.params import load_contact, load_model
from getup.ocp.problem import Problem
from getup.ocp.stage import Formulation, static_torques


def test_robust_set_and_task_override():
    base, t4 = load_margins("robust", "T1"), load_margins("robust", "T4")
    assert base.name == "robust" and base.cop == "exact"
    assert t4.cop_margin < base.cop_margin and t4.friction == base.friction
    # the plans that execute best and solve every stage (docs/simulation.md): 2S on T2,
    # else 4S-FM (named on T3, where 3S-E's coarse stage ends infeasible)
    assert [load_margins("robust", t).stages for t in ("T1", "T2", "T3", "T4")] == [
        "", "2S", "4S-FM", ""]


def test_unknown_set_and_bad_value(tmp_path):
    with pytest.raises(ConfigError, match="unknown margin set"):
        load_margins("nope", "T1")
    bad = tmp_path / "m.toml"
    bad.write_text("friction = 1.5\n")
    with pytest.raises(ConfigError, match="friction"):
        load_margins(bad, "T1")


def _problem(margins):
    model, cp, task = load_model(), load_contact("nominal"), load_task("T1")
    u0 = tuple(static_torques(model, cp, (1, 4, 5), np.asarray(task.q_start)))
    return Problem(model, task, Formulation("A", (1, 4, 5), True, 8, cp, u0, margins))


def test_without_margins_the_problem_is_the_papers():
    plain = _problem(None)
    assert list(plain.g_blocks) == ["defect", "foot", "law", "clear"]
    m = load_margins("robust", "T1")
    with_m = _problem(m)
    # 5 foot rows, 2 clearance rows (hip, shoulder), 3 landing rows (knee, elbow, hand)
    assert with_m.g_blocks["margin"] == 5 + 2 + 3
    assert with_m.nc == plain.nc + 10
    x = np.random.default_rng(0).normal(size=plain.layout.size)
    import casadi as ca

    g0 = ca.Function("g", [plain.nlp["x"]], [plain.nlp["g"]])(x)
    g1 = ca.Function("g", [with_m.nlp["x"]], [with_m.nlp["g"]])(x)
    g1 = np.asarray(g1).reshape(8, with_m.nc)[:, :plain.nc].ravel()
    assert np.array_equal(np.asarray(g0).ravel(), g1)  # the paper's rows, bit for bit
    assert np.all(with_m.lbg[plain.nc:with_m.nc] == -np.inf)  # interval 0 is free


def test_torque_margin_scales_the_planned_limits_only():
    m = load_margins("robust", "T1")
    plain, with_m = _problem(None), _problem(m)
    u_plain = plain.layout.split(plain.ubx)["u"]
    u_m = with_m.layout.split(with_m.ubx)["u"]
    np.testing.assert_allclose(u_m, m.torque * u_plain)


def test_contact_friction_rows_only_below_one(tmp_path):
    import dataclasses

    m = load_margins("robust", "T1")
    base = _problem(m).g_blocks["margin"]
    bounded = dataclasses.replace(m, contact_friction=0.7, contact_friction_floor=50.0)
    assert _problem(bounded).g_blocks["margin"] == base + 2 * 3  # +- rows at knee, elbow, hand
    floor_only = dataclasses.replace(m, contact_friction_floor=50.0)  # contact_friction = 1
    assert _problem(floor_only).g_blocks["margin"] == base
    f = tmp_path / "m.toml"
    f.write_text("contact_friction = 1.5\n")
    with pytest.raises(ConfigError, match="contact_friction"):
        load_margins(f, "T1")


def test_goal_box_bounds_the_final_pose_only_where_margins_hold():
    import dataclasses

    task = load_task("T1")
    m = dataclasses.replace(load_margins("robust", "T1"), goal_box=0.002)
    plain, boxed = _problem(None), _problem(m)
    q_lo_p, q_hi_p = plain.layout.split(plain.lbx)["q"], plain.layout.split(plain.ubx)["q"]
    q_lo, q_hi = boxed.layout.split(boxed.lbx)["q"], boxed.layout.split(boxed.ubx)["q"]
    goal = np.asarray(task.q_goal)
    np.testing.assert_allclose(q_hi[:, -1], np.minimum(goal + 0.002, task.bounds.q_max))
    np.testing.assert_allclose(q_lo[:, -1], np.maximum(goal - 0.002, task.bounds.q_min))
    np.testing.assert_allclose(q_hi_p[:, -1], np.minimum(goal + task.goal_tol,
                                                         task.bounds.q_max))
    np.testing.assert_array_equal(q_lo[:, :-1], q_lo_p[:, :-1])  # the other nodes unchanged
    wide = dataclasses.replace(m, goal_box=0.5)  # wider than goal_tol: goal_tol holds
    np.testing.assert_array_equal(_problem(wide).layout.split(_problem(wide).ubx)["q"], q_hi_p)


def test_hard_floor_set_is_robust_with_rest_poses_and_slow_landings():
    for t in ("T1", "T2", "T3", "T4"):
        r, h = load_margins("robust", t), load_margins("hard-floor", t)
        assert (h.cop_margin, h.fn_min, h.torque) == (r.cop_margin, r.fn_min, r.torque)
        assert h.friction <= r.friction
        assert h.rest_gap > 0 and r.rest_gap == 0 and r.goal_box == 0
    # the hand (T2) and the hip (T4) land: slower than robust's 0.3 m/s, and their lying
    # goals are rest states the plan ends at
    hard = [load_margins("hard-floor", t) for t in ("T1", "T2", "T3", "T4")]
    assert [m.approach_speed for m in hard] == [0.3, 0.1, 0.3, 0.1]
    assert [m.goal_box > 0 for m in hard] == [False, True, False, True]
    # the foot keeps friction in reserve where a hand slides (T2 after its landing, T3)
    assert [m.friction < load_margins("robust", t).friction
            for m, t in zip(hard, ("T1", "T2", "T3", "T4"))] == [False, True, True, False]


def test_cop_load_rows_hold_the_centre_of_pressure_at_a_fraction_of_the_load():
    """The toe and heel rows with cop_load = 0.5 against the formula evaluated here from the
    stage's own reaction output: (moment + (a0b - m) 0.5 fn0), ((a0f - m) 0.5 fn0 - moment),
    moment = u_1 - h0 ft0, in units of M g / FOOT_UNITS; cop_load = 1 gives the rows of a
    set without the field."""
    import dataclasses

    from getup.ocp.scaling import FOOT_UNITS
    from getup.ocp.stage import stage_function

    model, cp, task = load_model(), load_contact("nominal"), load_task("T1")
    base = load_margins("robust", "T1")
    rng = np.random.default_rng(3)
    args = {k: rng.normal(scale=0.3, size=5) for k in ("q0", "qd0", "q1", "qd1")}
    args["u"] = rng.normal(scale=30.0, size=5)
    args["fc"] = rng.uniform(0.0, 200.0, size=6)
    rows = {}
    for load in (1.0, 0.5):
        m = dataclasses.replace(base, cop_load=load)
        u0 = tuple(static_torques(model, cp, (1, 4, 5), np.asarray(task.q_start)))
        f = stage_function(model, task, Formulation("A", (1, 4, 5), True, 8, cp, u0, m))
        out = f(**args)
        rows[load] = np.asarray(out["margin"]).ravel()
        ft0, fn0 = np.asarray(out["reaction"]).ravel()
        moment = args["u"][0] - model.h0 * ft0
        scale = FOOT_UNITS / model.weight
        expect = [(moment + (model.a0b - m.cop_margin) * load * fn0) * scale,
                  ((model.a0f - m.cop_margin) * load * fn0 - moment) * scale]
        np.testing.assert_allclose(rows[load][3:5], expect, rtol=1e-12, atol=1e-12)
    plain = np.asarray(stage_function(model, task, Formulation(
        "A", (1, 4, 5), True, 8, cp, u0, base))(**args)["margin"]).ravel()
    np.testing.assert_array_equal(rows[1.0], plain)
    np.testing.assert_array_equal(rows[0.5][:3], rows[1.0][:3])  # the other rows unchanged
