"""The shipped start and goal poses are static equilibria under the nominal contact law."""

import numpy as np
import pytest

from getup.io.task import load_task
from getup.model.balance import balance
from getup.model.params import load_contact, load_model
from getup.solve.poses import task_poses

MODEL, NOMINAL = load_model(), load_contact("nominal")


@pytest.mark.parametrize("name", ["T1", "T2", "T3", "T4"])
def test_poses_are_static_equilibria_with_margins(name):
    task = load_task(name)
    for q in (task.q_start, task.q_goal):
        b = balance(MODEL, NOMINAL, task.active_contacts, np.asarray(q))
        # Foot loaded and its centre of pressure 2 cm inside the sole (u_1 = cop fn0). The
        # files store angles to 1e-6 rad, which the stiff law turns into up to 0.1 N and 1 mm.
        assert b.fn0 >= 70.0 - 0.1
        assert -MODEL.a0b + 0.02 - 1e-3 <= b.cop <= MODEL.a0f - 0.02 + 1e-3
        assert b.ft0 == pytest.approx(0.0, abs=1e-9)  # at rest, no friction anywhere
        assert np.all(np.abs(b.u) <= np.asarray(task.bounds.u_max))
        # Vertical balance: the ground carries the whole weight.
        assert b.fn0 + b.fc[1].sum() == pytest.approx(MODEL.weight, rel=1e-9)
        outside = [i for i in range(1, 6) if i not in task.active_contacts]
        assert np.all(b.heights[[i - 1 for i in outside]] >= 0.02 - 1e-6)


@pytest.mark.parametrize("name", ["T1", "T3"])
def test_stored_poses_are_what_the_equilibrium_solve_gives(name):
    task = load_task(name)
    start, goal = task_poses(MODEL, NOMINAL, task)
    assert np.allclose(start, task.q_start, atol=1e-5)
    assert np.allclose(goal, task.q_goal, atol=1e-5)


def test_prone_pose_rests_on_knee_elbow_and_hand():
    task = load_task("T1")
    b = balance(MODEL, NOMINAL, task.active_contacts, np.asarray(task.q_start))
    assert np.all(b.fc[1, [0, 3, 4]] >= 30.0 - 0.1)  # knee, elbow, hand each >= 30 N
    P_x_knee = MODEL.a[0] * np.cos(task.q_start[0])
    assert P_x_knee > MODEL.a0f  # body ahead of the toes


@pytest.mark.parametrize("name", ["T2", "T4"])
def test_the_equilibrium_solve_meets_the_default_margins(name):
    from getup.io.task import PoseMargins

    task = load_task(name)
    margins = task.poses
    assert margins == PoseMargins()  # a task without a [poses] table takes the defaults
    for q in task_poses(MODEL, NOMINAL, task):
        b = balance(MODEL, NOMINAL, task.active_contacts, q)
        assert b.fn0 >= margins.fn_min - 1e-4  # IPOPT meets the bounds to its tolerance
        assert (-MODEL.a0b + margins.cop_margin - 1e-5 <= b.cop
                <= MODEL.a0f - margins.cop_margin + 1e-5)
        outside = [i - 1 for i in range(1, 6) if i not in task.active_contacts]
        assert np.all(b.heights[outside] >= margins.clearance - 1e-6)


def test_pose_margins_are_task_data(tmp_path):
    from getup.io.records import ConfigError, data_path

    text = data_path("tasks/T3.toml").read_text().replace('name = "T3"', 'name = "T3-firm"')
    mine = tmp_path / "T3-firm.toml"
    mine.write_text(text + "\n[poses]\nfn_min = 150.0\ncop_margin = 0.04\n")
    task = load_task(str(mine))
    assert task.poses.fn_min == 150.0 and task.poses.clearance == 0.02  # others default
    start, _ = task_poses(MODEL, NOMINAL, task)
    b = balance(MODEL, NOMINAL, task.active_contacts, start)
    assert b.fn0 >= 150.0 - 1e-4  # IPOPT meets the bound to its tolerance
    assert -MODEL.a0b + 0.04 - 1e-5 <= b.cop <= MODEL.a0f - 0.04 + 1e-5
    mine.write_text(text + "\n[poses]\nfn_min = -1.0\n")
    with pytest.raises(ConfigError, match=r"poses\.fn_min: -1 is outside the allowed range"):
        load_task(str(mine))


def test_a_pose_a_stiff_law_stalls_short_of_tol_is_kept_when_it_balances():
    """IPOPT stops with Search_Direction_Becomes_Too_Small on this law (a robustness sweep's
    sample); the last iterate satisfies every constraint, so it is the pose."""
    import dataclasses

    import casadi as ca

    from getup.solve import poses

    model, task = load_model(), load_task("T3")
    law = dataclasses.replace(load_contact("nominal"), kappa=169642.96070714024,
                              f0=102.64238835698853)
    start, _ = poses.task_poses(model, law, task)
    b = balance(model, law, task.active_contacts, start)
    assert b.fn0 >= task.poses.fn_min - 1e-6
    assert -model.a0b + task.poses.cop_margin - 1e-6 <= b.cop <= model.a0f
    x = ca.SX.sym("x")
    infeasible = {"x": x, "g": x * 0 + 1.0}  # g = 1 against 2 <= g <= 3
    bounds = {"lbx": np.array([0.0]), "ubx": np.array([1.0]), "lbg": np.array([2.0]),
              "ubg": np.array([3.0])}
    assert not poses._feasible(infeasible, bounds, np.array([0.5]))
