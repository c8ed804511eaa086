"""Bad input at the edges: unreadable task files, ``--set`` keys, missing sub-command modules."""

import pytest

from cli_helpers import run_cli
from getup import cli


@pytest.mark.parametrize(
    ("make", "words"),
    [
        (lambda p: p.write_bytes(b"name = 'caf\xe9'\n"), "not UTF-8 text"),
        (lambda p: p.mkdir(), "is a directory"),
    ],
    ids=["latin-1", "directory"],
)
def test_unreadable_task_file_exits_2(tmp_path, capsys, make, words):
    path = tmp_path / "mine.toml"
    make(path)
    code, _, err = run_cli(["solve", str(path), "--out", str(tmp_path / "run")], capsys)
    assert code == 2, err
    assert err.startswith("getup: error: ") and len(err.strip().splitlines()) == 1, err
    assert str(path) in err and words in err and "Traceback" not in err
    assert not (tmp_path / "run").exists()


def test_a_missing_command_module_is_an_error(monkeypatch):
    monkeypatch.setattr(cli, "COMMAND_MODULES", (*cli.COMMAND_MODULES, "getup.cli_gone"))
    with pytest.raises(ImportError, match=r"getup\.cli_gone"):
        cli.build_parser()


def test_every_command_runs_the_handler_of_the_module_that_registers_it(capsys):
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    owners = {name: p.get_default("handler").__module__ for name, p in sub.choices.items()}
    assert set(owners.values()) == set(cli.COMMAND_MODULES)  # each module adds a command
    assert {"solve", "tasks", "check", "poses", "simulate", "plot", "animate", "report",
            "bench", "cache", "sweep"} <= set(owners)
    for name in owners:
        with pytest.raises(SystemExit) as exit_:
            cli.main([name, "--help"])
        assert exit_.value.code == 0
        assert capsys.readouterr().out.startswith(f"usage: getup {name}")
    assert cli.main(["tasks"]) == 0
    listed = [line.split()[0] for line in capsys.readouterr().out.splitlines()[:4]]
    assert listed == ["T1", "T2", "T3", "T4"]


def test_solve_with_a_model_of_ones_own(tmp_path, capsys):
    from getup.io.records import data_path
    from getup.io.runs import read_run

    text = data_path("model.toml").read_text()
    heavy = tmp_path / "heavy.toml"
    heavy.write_text(text.replace("m = [6.32, 20.7, 36.8, 3.96, 3.26]",
                                  "m = [6.64, 21.7, 38.6, 4.16, 3.42]"))
    out = tmp_path / "run"
    code = cli.main(["solve", "T1", "--set", "N=30", "--stages", "1S", "--model", str(heavy),
                     "--out", str(out), "--quiet"])
    # The shipped poses do not balance the heavier body: solve says so and IPOPT cannot
    # start from an infeasible first interval (examples/another_body.py recomputes them).
    assert code == 1
    assert "q_start is not a static equilibrium of this body" in capsys.readouterr().err
    assert read_run(out).summary["model"]["m"] == [6.64, 21.7, 38.6, 4.16, 3.42]
    heavy.write_text(text.replace("g = 9.81", "g = -9.81"))
    with pytest.raises(SystemExit) as exit_:
        cli.main(["solve", "T1", "--model", str(heavy), "--out", str(tmp_path / "bad")])
    assert exit_.value.code == 2
    assert "heavy.toml: g" in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()


@pytest.mark.parametrize("given", ["T1", "path"])
def test_poses_write_with_a_model_refuses_shipped_tasks(capsys, given):
    from getup.io.records import data_path

    task = "T1" if given == "T1" else str(data_path("tasks/T1.toml"))
    with pytest.raises(SystemExit) as exit_:
        cli.main(["poses", task, "--write", "--model", str(data_path("model.toml"))])
    assert exit_.value.code == 2
    assert "copy it to a .toml of yours" in capsys.readouterr().err


@pytest.mark.parametrize(("flags", "text"), [
    (["--set", "N=1e9"], "--set N: expected an integer in [4, 2000], got 1000000000.0"),
    (["--N", "1000000000"], "--N: 1e+09 is outside the allowed range [4, 2000]"),
    (["--set", "N=3"], "--set N: 3 is outside the allowed range [4, 2000]"),
    (["--set", "T=nan"], "--set T: must be finite, got nan"),
    (["--T", "0"], "--T: 0 is outside the allowed range (0, 60] s"),
    (["--set", "active_contacts=[]"], "--set active_contacts: empty; the set F needs"),
    (["--set", "N=30", "--N", "40"], "--set N: given twice (--N and --T count as --set N"),
])
def test_a_bad_value_is_blamed_on_the_flag_that_gave_it(tmp_path, capsys, flags, text):
    code, _, err = run_cli(["solve", "T1", *flags, "--out", str(tmp_path / "run"), "--quiet"],
                           capsys)
    assert code == 2 and err.startswith(f"getup: error: {text}") and err.count("\n") == 1, err
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("args", [
    ["solve", "T1", "--N", "abc"], ["solve"], ["solve", "T1", "--colour", "3"],
    ["animate", "RUN", "--format", "webm"], ["simulate", "RUN", "--dt", "fast"],
    ["cache", "--older-than", "-1"], [],
])
def test_the_parsers_own_errors_are_one_line_too(capsys, args):
    code, _, err = run_cli(args, capsys)
    assert code == 2 and err.startswith("getup") and "error: " in err, err
    assert len(err.strip().splitlines()) == 1 and "usage:" not in err, err


@pytest.mark.parametrize("args", [["bench", "--timeout", "inf"],
                                  ["sweep", "grid", "--timeout", "inf"]])
def test_an_infinite_timeout_is_refused(tmp_path, capsys, args):
    code, _, err = run_cli([*args, "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "--timeout: must be a positive number of seconds, got inf" in err, err
    assert not (tmp_path / "o").exists()
