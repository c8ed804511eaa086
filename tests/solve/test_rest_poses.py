"""Rest poses on a rigid floor (a margin set's rest_gap), judged with the test's own
kinematics and the contact law's formula (docs/conventions.md), not the planner's. The poses
are rounded to 1e-6 rad, which moves a height by about 1 um and the foot's load by 0.1 N."""

import dataclasses

import numpy as np
import pytest

from getup.io.margins import load_margins
from getup.io.task import load_task
from getup.model.params import load_contact, load_model
from getup.solve.poses import rest_poses


def _heights(model, q):
    """O1..O5 heights (m) and the links' COM x (m): the formulas of docs/conventions.md."""
    theta = np.cumsum(q)
    e = np.stack([np.cos(theta), np.sin(theta)], axis=1)
    O = np.zeros((6, 2))
    O[0] = (0.0, model.h0)
    for i in range(5):
        O[i + 1] = O[i] + model.a[i] * e[i]
    com = O[:5] + (np.asarray(model.a) - np.asarray(model.c))[:, None] * e
    return O, com


def _law(y, cp):
    return cp.f0 * np.log2(1.0 + 2.0 ** (-cp.kappa * y / cp.f0))


def _foot(model, cp, active, q):
    """At rest (no friction): fn0 = M g - sum fn_i, and the ankle torque
    u_1 = sum m_i g x_com_i - sum fn_i x_i, so x_p = u_1 / fn0."""
    O, com = _heights(model, q)
    fn = np.zeros(5)
    for i in active:
        fn[i - 1] = _law(O[i, 1], cp)
    weight = sum(model.m) * model.g
    fn0 = weight - fn.sum()
    u1 = model.g * float(np.dot(model.m, com[:, 0])) - float(np.dot(fn, O[1:, 0]))
    return O[1:, 1], fn0, u1 / fn0


@pytest.mark.parametrize("task_name", ["T1", "T3"])
def test_a_lying_start_becomes_a_rest_state_on_a_rigid_floor(task_name):
    model, cp, task = load_model(), load_contact("nominal"), load_task(task_name)
    m = load_margins("hard-floor", task_name)
    q_start, q_goal = rest_poses(model, cp, task, m)
    assert q_goal == tuple(task.q_goal)  # a standing goal: no touching point, unchanged
    y0, fn0_task, _ = _foot(model, cp, task.active_contacts, np.asarray(task.q_start))
    touching = [i for i in task.active_contacts if abs(y0[i - 1]) < 0.01]
    y, fn0, xp = _foot(model, cp, task.active_contacts, np.asarray(q_start))
    assert touching and all(abs(y[i - 1]) <= m.rest_gap + 5e-6 for i in touching)
    assert all(y[i - 1] >= m.clearance - 5e-6 for i in range(1, 6) if i not in touching)
    assert fn0 >= m.rest_fn_min - 0.5 > fn0_task  # the task's foot held 70 N
    assert -model.a0b + m.rest_cop_margin - 1e-5 <= xp <= model.a0f - m.rest_cop_margin + 1e-5
    assert np.max(np.abs(np.subtract(q_start, task.q_start))) <= task.poses.reach


def test_a_lying_goal_becomes_a_rest_state_and_a_standing_start_stays():
    model, cp, task = load_model(), load_contact("nominal"), load_task("T4")
    m = load_margins("hard-floor", "T4")
    q_start, q_goal = rest_poses(model, cp, task, m)
    assert q_start == tuple(task.q_start)
    y, fn0, xp = _foot(model, cp, task.active_contacts, np.asarray(q_goal))
    assert fn0 >= m.rest_fn_min - 0.5
    assert max(abs(y[1]), abs(y[4])) <= m.rest_gap + 5e-6  # hip and hand rest on the floor
    assert -model.a0b + m.rest_cop_margin - 1e-5 <= xp <= model.a0f - m.rest_cop_margin + 1e-5


def test_an_impossible_rest_pose_is_an_error():
    model, cp, task = load_model(), load_contact("nominal"), load_task("T1")
    m = dataclasses.replace(load_margins("hard-floor", "T1"), rest_fn_min=690.0)
    with pytest.raises(RuntimeError, match="no static equilibrium"):
        rest_poses(model, cp, task, m)
