"""The shipped start and goal poses are static equilibria under the nominal contact law."""

import numpy as np

from getup.io.task import load_task
from getup.model.params import load_contact, load_model

MODEL, NOMINAL = load_model(), load_contact("nominal")


def test_unbalanced_says_why_a_pose_does_not_hold_a_body():
    import dataclasses

    from getup.model.balance import unbalanced

    task = load_task("T3")
    mods = tuple(task.active_contacts)
    assert unbalanced(MODEL, NOMINAL, mods, task.q_start, task.bounds.u_max) is None
    heavy = dataclasses.replace(MODEL, m=tuple(1.05 * m for m in MODEL.m),
                                I=tuple(1.05 * i for i in MODEL.I))
    why = unbalanced(heavy, NOMINAL, mods, task.q_start, task.bounds.u_max)
    assert why is not None and "centre of pressure" in why
    weak = np.full(5, 1.0)  # 1 N m holds nothing
    assert "needs" in unbalanced(MODEL, NOMINAL, mods, task.q_start, weak)


def test_unbalanced_sees_a_foot_pulled_off_the_ground():
    import dataclasses

    from getup.model.balance import unbalanced

    task = load_task("T1")  # knee, elbow and hand on the ground
    pushy = dataclasses.replace(NOMINAL, f0=1.0e5)  # 1e5 N at zero height: the floor lifts it
    why = unbalanced(MODEL, pushy, tuple(task.active_contacts), task.q_start, task.bounds.u_max)
    assert why is not None and "pulled off the ground" in why
