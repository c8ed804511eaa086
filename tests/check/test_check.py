"""getup check: every row can fail, and a tampered summary is a usage error."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

from getup.check import SummaryError, check_run
from getup.io.runs import RunFormatError, read_run


def _with_summary(run, **changes):
    summary = copy.deepcopy(run.summary)
    for key, value in changes.items():
        section, _, field = key.partition(".")
        if field:
            summary[section][field] = value
        else:
            summary[section] = value
    return dataclasses.replace(run, summary=summary)


def _verdicts(run) -> dict[str, bool]:
    return {r.name: r.ok for r in check_run(run)}


def test_rate_and_torque_bounds_are_checked(solve_small):
    run = read_run(solve_small("T1", "A", "F+C", "2S", N=30)[1])
    assert _verdicts(run)["rate bounds"] and _verdicts(run)["torque bounds"]
    u_peak = np.abs(run.traj["u"]).max(axis=0)
    qd_peak = float(np.abs(run.traj["qd"]).max())
    tight_u = _with_summary(run, **{"bounds.u_max": list(0.9 * u_peak)})
    assert not _verdicts(tight_u)["torque bounds"]
    tight_qd = _with_summary(run, **{"bounds.qd_max": 0.9 * qd_peak})
    assert not _verdicts(tight_qd)["rate bounds"]
    # IPOPT's bound relaxation (1e-8 of a scaled bound) is not a violation; 1e-3 N m is.
    assert _verdicts(_with_summary(run, **{"bounds.u_max": list(u_peak - 4e-6)}))["torque bounds"]
    assert not _verdicts(_with_summary(run, **{"bounds.u_max": list(u_peak - 1e-3)}))[
        "torque bounds"]
    # Interval 0's fixed holding torques are reported on their own row.
    u_max = np.asarray(run.summary["bounds"]["u_max"])
    traj = {k: v.copy() for k, v in run.traj.items()}
    traj["u"][0, 0] = u_max[0] + 1.0
    verdicts = _verdicts(dataclasses.replace(run, traj=traj))
    assert not verdicts["start torques"] and verdicts["torque bounds"]


@pytest.mark.parametrize("key, value, message", [
    ("model.colour", "red", r"model\.colour: unknown field"),
    ("T", None, r"T: None is not a positive number"),
    ("contact.kappa", -1.0, r"contact\.kappa"),
    ("model.c", [0.208, 0.173, 0.179, 0.119, 0.5], r"model\.c\[4\]: 0\.5 m exceeds"),
    ("margins", {"name": "m", "cop": "centre"}, r"margins\.cop_margin: missing"),
    ("active_contacts", [1, 1], r"active_contacts"),
])
def test_a_tampered_summary_names_the_field(solve_small, key, value, message):
    run = read_run(solve_small("T1", "A", "F+C", "2S", N=30)[1])
    with pytest.raises(SummaryError, match=message) as caught:
        check_run(_with_summary(run, **{key: value}))
    assert isinstance(caught.value, RunFormatError)  # the CLI's usage error


def test_a_multi_stage_run_without_its_warm_start_fails_the_check(tmp_path):
    from viz_fixtures import make_run

    rows = {r.name: r for r in check_run(read_run(make_run(tmp_path / "a", warm=False)))}
    assert not rows["warm start file"].ok
    rows = {r.name: r for r in check_run(read_run(make_run(tmp_path / "b")))}
    assert rows["warm start file"].ok
    one = {r.name for r in check_run(read_run(make_run(tmp_path / "c", warm=False,
                                                       stages="1S")))}
    assert "warm start file" not in one


def _tampered(run, summary_changes=None, traj_change=None):
    """A copy of ``run`` with summary entries replaced and/or the arrays edited in place."""
    out = _with_summary(run, **(summary_changes or {}))
    if traj_change is not None:
        traj = {k: v.copy() for k, v in run.traj.items()}
        traj_change(traj, out.summary)
        out = dataclasses.replace(out, traj=traj)
    return out


def _nudge(key, index, delta):
    def change(traj, summary):
        traj[key][index] += delta
    return change


def _heel(traj, summary):
    fn0 = traj["foot"][:, 1]
    k = int(np.argmax(fn0))
    traj["u"][k, 0] = -2.0 * summary["model"]["a0b"] * fn0[k]  # pressure far behind the heel


TAMPERS = {
    "kinematic defect (6a)": ({}, _nudge("q", (12, 2), 0.01)),
    "dynamic defect (6b)": ({}, _nudge("u", (12, 2), 5.0)),
    "contact law": ({}, _nudge("fc", (3, 0, 0), 5.0)),             # the knee's ft only
    "foot reaction": ({}, _nudge("foot", (3, 0), 5.0)),            # the stored ft0 only
    "friction cone": ({"contact.mu": 0.02}, None),
    "centre of pressure": ({"model.a0f": 1e-4}, None),             # the toe side
    "non-penetration": ({"active_contacts": [4, 5]}, None),       # the loaded knee unmodelled
    "foot normal force (5a)": ({}, _nudge("fc", (20, 0, 1), 2000.0)),  # the knee lifts the body
    "joint positions P": ({}, _nudge("P", (7, 3, 1), 1e-6)),
    "start pose": ({}, _nudge("q", (0, 1), 0.01)),
    "rest at start and end": ({}, _nudge("qd", (-1, 3), 0.1)),     # the last node only
}


@pytest.mark.parametrize("row", sorted(TAMPERS))
def test_every_check_row_fails_on_a_run_tampered_for_it(solve_small, row):
    run = read_run(solve_small("T1", "A", "F+C", "2S", N=30)[1])
    assert _verdicts(run)[row]
    summary_changes, traj_change = TAMPERS[row]
    assert not _verdicts(_tampered(run, summary_changes, traj_change))[row]


def test_the_heel_side_goal_box_and_joint_bounds_fail_too(solve_small):
    run = read_run(solve_small("T1", "A", "F+C", "2S", N=30)[1])
    assert not _verdicts(_tampered(run, traj_change=_heel))["centre of pressure"]
    # A knee friction force of three body weights leaves the foot a backward ft0 < -fn0.
    weight = sum(run.summary["model"]["m"]) * run.summary["model"]["g"]
    pushed = _tampered(run, traj_change=_nudge("fc", (3, 0, 0), 3 * weight))
    assert not _verdicts(pushed)["friction cone"]
    tol = run.summary["goal_tol"]
    goal = np.asarray(run.summary["q_goal"]) + 3 * tol  # q_N is within tol of the goal
    assert not _verdicts(_tampered(run, {"q_goal": list(goal)}))["goal box"]
    q_max = list(run.summary["bounds"]["q_max"])
    q_max[1] = float(run.traj["q"][:, 1].max()) - 0.01
    assert not _verdicts(_tampered(run, {"bounds.q_max": q_max}))["joint bounds"]


def test_the_pseudo_static_row_fails_on_a_tampered_static_run(solve_small, tmp_path_factory):
    plan = tmp_path_factory.mktemp("plans") / "static-only.toml"
    plan.write_text('name = "static-only"\n\n[[stages]]\nname = "pseudo-static"\n'
                    'model = "static"\ncontact = "relaxed"\n')
    code, folder = solve_small("T4", "A", "F+C", str(plan), N=30)
    run = read_run(folder)
    assert code == 0 and _verdicts(run)["pseudo-static"]
    assert not _verdicts(_tampered(run, traj_change=_nudge("u", (12, 2), 5.0)))["pseudo-static"]


def test_a_run_planned_with_margins_is_judged_against_them(tmp_path):
    import getup
    from getup.io.margins import load_margins

    margins = load_margins("robust", "T4")
    outcome = getup.solve_task(getup.load_task("T4", ["N=30"]), margins=margins)
    run = read_run(outcome.write(tmp_path / "robust"))
    assert run.summary["margins"]["name"] == "robust"
    rows = {r.name: r for r in check_run(run)}
    assert all(r.ok for r in rows.values()), [r.line() for r in rows.values() if not r.ok]
    assert not rows["exact centre of pressure"].info  # the margin set asks for x_p
    slower = _with_summary(run, **{"margins.approach_speed": 1e-3})
    assert not {r.name: r.ok for r in check_run(slower)}["approach speed"]
    weaker = _with_summary(run, **{"margins.torque": 0.1})
    assert not {r.name: r.ok for r in check_run(weaker)}["torque bounds"]
    assert "contact friction" not in rows  # contact_friction = 1: no such limit
    stuck = _with_summary(run, **{"margins.contact_friction": 0.01,
                                  "margins.contact_friction_floor": 0.0})
    assert not {r.name: r.ok for r in check_run(stuck)}["contact friction"]
    paper = _with_summary(run, margins=None)
    assert {r.name: r.info for r in check_run(paper)}["exact centre of pressure"]
