"""Stage plans are checked whole before any solve."""

from __future__ import annotations

import pytest

from getup.cli import main
from getup.io.runs import read_run
from getup.solve.plan import load_plan
from plan_fixtures import IPOPT_PLAN, PLAN


def test_solve_with_such_a_plan_exits_2_before_solving(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(PLAN)
    out = tmp_path / "run"
    with pytest.raises(SystemExit) as exit_:
        main(["solve", "T1", "--stages", str(path), "--out", str(out), "--quiet"])
    assert exit_.value.code == 2
    assert "stages[1].contact" in capsys.readouterr().err
    assert not out.exists()


def test_stage_ipopt_options_are_data_and_take_effect(tmp_path):
    path = tmp_path / "tuned.toml"
    path.write_text(IPOPT_PLAN)
    plan = load_plan(path)
    assert plan.stages[0].ipopt == (("mu_init", 0.01), ("max_soc", 2))
    assert plan.stages[1].ipopt == ()
    out = tmp_path / "run"
    code = main(["solve", "T1", "--set", "N=30", "--stages", str(path), "--out", str(out),
                 "--quiet"])
    summary = read_run(out).summary
    last = summary["stages"][1]
    assert last["iterations"] <= 5  # the stage's own max_iter
    assert code == (0 if summary["success"] else 1)
    assert summary["success"] == last["success"]
    assert summary["stages"][0]["ipopt"] == {"mu_init": 0.01, "max_soc": 2}
    assert summary["stages"][1]["ipopt"] == {}
    first = next(line.split() for line in (out / "ipopt-stage1.log").read_text().splitlines()
                 if line.strip().startswith("0 "))
    assert first[4] == "-2.0"  # lg(mu) of iteration 0: mu_init = 1e-2, not IPOPT's 0.1
