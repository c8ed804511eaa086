"""Where a run folder may go, and command-line values: refused before any solve, exit 2."""

import os

import pytest

from cli_helpers import run_cli
from getup.io.outputs import RUN, check_output
from getup.io.records import ConfigError, data_path
from getup.io.task import load_task
from viz_fixtures import make_run


def test_force_replaces_only_run_folders(tmp_path, capsys):
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "thesis.tex").write_text("data")
    code, _, err = run_cli(["solve", "T4", "--N", "30", "--out", str(precious), "--force"],
                           capsys)
    assert code == 2 and "is not a run folder" in err
    assert (precious / "thesis.tex").read_text() == "data"
    empty = tmp_path / "empty"
    empty.mkdir()
    check_output(empty, RUN, force=True)  # an empty folder may be used


@pytest.mark.parametrize(("where", "said"), [("file", "exists and is not a folder"),
                                             ("under-file", "is a file, not a folder"),
                                             ("cwd", "is the current directory"),
                                             ("parent", "is the current directory")])
def test_impossible_destinations_are_refused(tmp_path, monkeypatch, capsys, where, said):
    (tmp_path / "afile").write_text("x")
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    out = {"file": str(tmp_path / "afile"), "under-file": str(tmp_path / "afile" / "run"),
           "cwd": ".", "parent": ".."}[where]
    code, stdout, err = run_cli(["solve", "T4", "--N", "30", "--out", out, "--force"], capsys)
    assert code == 2 and err.startswith("getup: error: ") and said in err
    assert "stage 1" not in stdout  # refused before the solve
    assert sorted(os.listdir(tmp_path)) == ["afile", "work"] and not os.listdir(work)


def test_a_key_given_twice_is_refused(capsys):
    code, _, err = run_cli(["solve", "T1", "--N", "30", "--set", "N=-3"], capsys)
    assert code == 2 and "--set N: given twice (--N and --T count as --set N" in err
    with pytest.raises(ConfigError, match=r"^overrides: N: given twice$") as info:
        load_task("T1", ["N=30", "N=-3"])
    assert (info.value.field, info.value.key) == ("overrides", "N")


def test_command_line_values_are_blamed_on_the_command_line(capsys):
    code, _, err = run_cli(["solve", "T1", "--N", "-3"], capsys)
    assert code == 2
    assert err == "getup: error: --N: -3 is outside the allowed range [4, 2000]\n", err
    code, _, err = run_cli(["solve", "T1", "--set", "weights.qd=-1"], capsys)
    assert code == 2 and err.startswith("getup: error: --set weights.qd: -1 is outside"), err
    knee = "bounds.q_max=[2.55, 0.1, 0.35, 0.30, 2.60]"  # the start pose's knee is outside
    code, _, err = run_cli(["solve", "T1", "--set", knee], capsys)
    assert code == 2 and err.startswith("getup: error: T1.toml: q_start[1]:"), err
    assert err.endswith("(with --set bounds.q_max from the command line)\n"), err


def test_dot_dot_is_resolved_before_the_checks(tmp_path, monkeypatch, capsys):
    precious = tmp_path / "precious"
    precious.mkdir()
    (precious / "thesis.tex").write_text("data")
    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli(["solve", "T4", "--N", "30", "--out", "nope/../precious"], capsys)
    assert code == 2 and "exists" in err
    assert (precious / "thesis.tex").read_text() == "data" and not (tmp_path / "nope").exists()


def test_a_folder_holding_an_input_is_not_replaced(tmp_path, capsys):
    run = make_run(tmp_path / "runA")
    mine = run / "mine.toml"
    mine.write_text(data_path("tasks", "T4.toml").read_text().replace('name = "T4"',
                                                                       'name = "mine"'))
    code, _, err = run_cli(["solve", str(mine), "--N", "30", "--out", str(run), "--force"],
                           capsys)
    assert code == 2 and "an input of this command" in err and mine.exists()


def test_a_folder_holding_a_margin_set_or_the_warm_start_is_not_replaced(tmp_path, capsys):
    run = make_run(tmp_path / "runA")
    margins = run / "mine.toml"
    margins.write_text(data_path("margins", "robust.toml").read_text())
    code, _, err = run_cli(["solve", "T4", "--N", "30", "--margins", str(margins),
                            "--out", str(run), "--force"], capsys)
    assert code == 2 and "an input of this command" in err and margins.exists()
    code, _, err = run_cli(["solve", "T4", "--N", "30", "--warm-start", str(run),
                            "--out", str(run), "--force"], capsys)
    assert code == 2 and "an input of this command" in err and (run / "summary.json").exists()
