"""Full-size solves (N = 100) of the four tasks with the default strategy; `pytest -m slow`."""

import pytest

from getup.check import check_run
from getup.cli.solve import run_solve
from getup.io.runs import read_run


@pytest.mark.slow
@pytest.mark.parametrize("task", ["T1", "T2", "T3", "T4"])
def test_default_strategy_solves_and_passes_check(tmp_path, task):
    code = run_solve(task, out=str(tmp_path / task), quiet=True)
    run = read_run(tmp_path / task)
    assert code == 0 and run.summary["success"]
    assert run.summary["N"] == 100
    assert run.summary["n_variables"] == 1485 + 2 * len(run.summary["active_contacts"]) * 100
    failed = [r.line() for r in check_run(run) if not r.ok]
    assert not failed, failed


@pytest.mark.slow
@pytest.mark.parametrize("task", ["T1", "T2", "T3", "T4"])
def test_our_three_stage_plan_solves_and_passes_check(tmp_path, task):
    code = run_solve(task, stages="3S-E", out=str(tmp_path / task), quiet=True)
    run = read_run(tmp_path / task)
    assert code == 0 and run.summary["success"]
    assert not [r.line() for r in check_run(run) if not r.ok]


@pytest.mark.slow
@pytest.mark.parametrize("task", ["T1", "T2", "T3", "T4"])
def test_every_stage_of_every_robust_plan_solves(task):
    import getup

    summary = getup.setup_solve(task, margins="robust").solve().summary
    assert summary["success"] and not summary["strategy"]["fallback"]
    assert all(s["success"] for s in summary["stages"]), [s["status"] for s in summary["stages"]]
