"""Hostile input a new user gives: every case is refused in one line, exit 2, nothing written.

Each row is a command on a synthetic run folder ``R`` (no solver involved) in a scratch
folder that is the current directory; the folder is compared before and after.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from cli_helpers import run_cli
from viz_fixtures import make_run


def _state(root: Path) -> dict[str, str]:
    """Every entry under ``root`` and the hash of each file's bytes."""
    return {str(p.relative_to(root)): (hashlib.sha256(p.read_bytes()).hexdigest()
                                       if p.is_file() else "dir")
            for p in sorted(root.rglob("*"))}


@pytest.fixture
def work(tmp_path, monkeypatch):
    make_run(tmp_path / "R")
    monkeypatch.chdir(tmp_path)
    return tmp_path


def _refused(args: list[str], work: Path, capsys, *words: str) -> str:
    before = _state(work)
    code, _, err = run_cli(args, capsys)
    last = err.strip().splitlines()[-1] if err.strip() else ""
    assert code == 2, err
    assert "Traceback" not in err and last.startswith("getup") and " error: " in last, err
    for word in words:
        assert word in last, err
    assert _state(work) == before, "something was written or changed"
    return last


EMPTY = [
    (["solve", "T1", "--out", ""], "--out"),
    (["solve", "T1", "--stages", "", "--out", "x"], "--stages"),
    (["solve", "T1", "--model", "", "--out", "x"], "--model"),
    (["solve", "T1", "--warm-start", "", "--out", "x"], "--warm-start"),
    (["poses", "T1", "--model", ""], "--model"),
    (["plot", "R", "--out", ""], "--out"),
    (["plot", "R", "--strip", "", "--out", "f"], "--strip"),
    (["animate", "R", "--format", "html", "--out", ""], "--out"),
    (["animate", "R", "--format", "html", "--sim", ""], "--sim"),
    (["report", "R", "--out", ""], "--out"),
    (["bench", "--tasks", "T1", "--out", ""], "--out"),
    (["sweep", "grid", "--out", ""], "--out"),
]


@pytest.mark.parametrize(("args", "flag"), EMPTY, ids=[" ".join(a) for a, _ in EMPTY])
def test_an_empty_name_or_path_is_refused_not_taken_as_the_default(work, capsys, args, flag):
    _refused(args, work, capsys, flag, "empty")


@pytest.mark.parametrize(("flag", "value", "item"), [("--tasks", "T1,,T2", 2),
                                                     ("--strategies", "A:F+C:1S,", 2),
                                                     ("--tasks", ",T1", 1)])
def test_a_bench_list_with_an_empty_item_is_refused(work, capsys, flag, value, item):
    _refused(["bench", flag, value, "--out", "b"], work, capsys, flag, f"item {item} is empty")


@pytest.mark.parametrize("extra", [[], ["--samples", "2"]], ids=["one", "monte-carlo"])
def test_a_run_a_simulation_cannot_use_is_one_line(work, capsys, extra):
    """The synthetic run has no bounds.u_max: the simulation's reader refuses it (a
    RunFormatError), which the command line says in one line whatever command let it by."""
    _refused(["simulate", "R", "--dt", "0.02", *extra], work, capsys, "bounds.u_max")


@pytest.mark.parametrize(("old", "new", "flag", "words"), [
    ("N = 100", "N = 3.5", ["--N", "20"], "N: expected an integer in [4, 2000], got 3.5"),
    ("N = 100", "N = 1000000000", ["--set", "N=20"], "N: 1e+09 is outside"),
    ("T = 5.0", "T = nan", ["--T", "2"], "T: must be finite"),
], ids=["N-float", "N-huge", "T-nan"])
def test_a_malformed_task_file_is_refused_even_where_a_flag_replaces_the_field(
        work, capsys, old, new, flag, words):
    from getup.io.records import data_path

    text = data_path("tasks/T1.toml").read_text().replace('name = "T1"', 'name = "mine"')
    (work / "mine.toml").write_text(text.replace(old, new, 1))
    _refused(["solve", "mine.toml", *flag, "--stages", "1S", "--out", "x"], work, capsys,
             "mine.toml: ", words)


@pytest.mark.parametrize(("old", "new", "words"), [
    ('stages = "2S"', 'stages = "9S"', "tasks.T2.stages: unknown stage plan '9S'"),
    ("[tasks.T4]\ncop_margin = 0.02", "[tasks.T4]\ncop_margin = -1.0", "tasks.T4.cop_margin"),
], ids=["plan", "value"])
def test_a_margin_set_is_checked_in_every_task_table_not_only_the_one_solved(
        work, capsys, old, new, words):
    from getup.io.records import data_path

    text = data_path("margins/robust.toml").read_text()
    assert old in text
    (work / "m.toml").write_text(text.replace(old, new, 1))
    _refused(["solve", "T1", "--margins", "m.toml", "--stages", "1S", "--N", "20", "--out",
              "x"], work, capsys, "m.toml: ", words)


@pytest.mark.parametrize("name", ['""', '"  "'], ids=["empty", "blank"])
def test_a_task_file_without_a_name_is_refused_even_with_out(work, capsys, name):
    from getup.io.records import data_path

    text = data_path("tasks/T1.toml").read_text().replace('name = "T1"', f"name = {name}")
    (work / "mine.toml").write_text(text)
    _refused(["solve", "mine.toml", "--stages", "1S", "--N", "20", "--out", "x"], work, capsys,
             "mine.toml: name: empty")


@pytest.mark.parametrize("field", ["stages", "model", "margins", "warm_start"])
def test_setup_solve_refuses_an_empty_name_as_the_command_line_does(field):
    import getup

    with pytest.raises(getup.ConfigError, match="empty") as exc:
        getup.setup_solve("T1", **{field: ""})
    assert exc.value.field == field


@pytest.mark.parametrize(("field", "value"), [("task", 123), ("task", None), ("stages", 3),
                                              ("model", ["m.toml"])])
def test_setup_solve_refuses_an_argument_of_another_kind(field, value):
    import getup

    args = {"task": "T1", field: value}
    with pytest.raises(getup.ConfigError, match="expected a name or a path") as exc:
        getup.setup_solve(args.pop("task"), **args)
    assert exc.value.field == field


def test_lqr_gains_that_diverge_are_a_config_error_of_dt_not_a_linalg_error():
    """At the largest allowed step a short plan's Riccati recursion can blow up (a real
    N = 20 run at --dt 0.02 gave numpy's 'Singular matrix' traceback)."""
    import numpy as np

    from getup.io.records import ConfigError
    from getup.sim.lqr import riccati

    A = np.tile(1e160 * np.eye(10), (3, 1, 1))
    B = np.full((3, 10, 5), 1e-3)
    with pytest.raises(ConfigError, match="LQR gains diverge") as exc:
        riccati(A, B, np.eye(10), np.eye(5), np.eye(10))
    assert exc.value.field == "dt"
    K, _ = riccati(np.tile(np.eye(10), (3, 1, 1)), B, np.eye(10), np.eye(5), np.eye(10))
    assert np.isfinite(K).all()
