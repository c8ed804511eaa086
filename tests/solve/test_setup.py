"""``getup.setup_solve`` is what ``getup solve`` does: the same problem, bit for bit the same
trajectory, and the command's rules (a margin set's N and plan, overrides) in the library."""

import numpy as np
import pytest

import getup
from cli_helpers import run_cli
from getup.io.runs import read_run


def test_the_api_and_the_command_give_the_same_trajectory(tmp_path, capsys):
    code, _, err = run_cli(["solve", "T4", "--stages", "2S", "--N", "20", "--set",
                            "weights.qd=0.2", "--set", "contact.mu=0.9", "--out",
                            str(tmp_path / "cli"), "--quiet"], capsys)
    assert code == 0, err
    setup = getup.setup_solve("T4", stages="2S", overrides=["weights.qd=0.2", "contact.mu=0.9",
                                                            "N=20"])
    folder = setup.solve().write(tmp_path / "api")
    cli, api = read_run(tmp_path / "cli"), read_run(folder)
    def stages(run):
        return [(s["status"], s["iterations"], s["objective"]) for s in run.summary["stages"]]

    assert stages(cli) == stages(api)
    for key in ("t", "q", "qd", "u", "fc", "foot", "P"):
        assert np.array_equal(cli.traj[key], api.traj[key]), key


def test_a_margin_set_brings_its_grid_and_plan_unless_told_otherwise():
    setup = getup.setup_solve("T2", margins="robust")
    margins = getup.load_margins("robust", "T2")
    assert setup.strategy.plan.name == margins.stages
    assert setup.task.N == (margins.N or getup.load_task("T2").N)
    told = getup.setup_solve("T2", margins="robust", stages="1S", overrides=["N=40"])
    assert told.strategy.plan.name == "1S" and told.task.N == 40


def test_overrides_are_a_list_not_a_string():
    with pytest.raises(getup.ConfigError, match="overrides"):
        getup.setup_solve("T1", overrides="N=60")
