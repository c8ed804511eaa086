"""getup check: the bound rows can fail, and a tampered summary is a usage error."""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest

from getup.check import check_run
from getup.config import ConfigError
from getup.runio import read_run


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
])
def test_a_tampered_summary_names_the_field(solve_small, key, value, message):
    run = read_run(solve_small("T1", "A", "F+C", "2S", N=30)[1])
    with pytest.raises(ConfigError, match=message):
        check_run(_with_summary(run, **{key: value}))


def test_a_multi_stage_run_without_its_warm_start_fails_the_check(tmp_path):
    from viz_fixtures import make_run

    rows = {r.name: r for r in check_run(read_run(make_run(tmp_path / "a", warm=False)))}
    assert not rows["warm start file"].ok
    rows = {r.name: r for r in check_run(read_run(make_run(tmp_path / "b")))}
    assert rows["warm start file"].ok
    one = {r.name for r in check_run(read_run(make_run(tmp_path / "c", warm=False,
                                                       stages="1S")))}
    assert "warm start file" not in one
