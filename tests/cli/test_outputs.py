"""Every writing command refuses, with one line naming the flag and exit 2, a destination it
may not replace, before any work: nothing of a user's is touched."""

from __future__ import annotations

import os

import pytest

from cli_helpers import run_cli
from getup.io.records import data_path
from getup.io.runs import read_run
from viz_fixtures import make_run, make_simulation


def _listing(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


@pytest.mark.parametrize("args", [
    ["report", "{run}", "--out", "{run}/summary.json"],
    ["report", "{run}", "--out", "{run}/summary.json", "--force"],
    ["animate", "{run}", "--format", "html", "--out", "{run}/trajectory.npz", "--force"],
    ["animate", "{run}", "--format", "mp4", "--out", "{run}/warmstart.npz"],
    ["plot", "{run}", "--strip", "{run}/ipopt-stage1.log", "--force"],
])
def test_no_command_writes_over_a_runs_inputs(tmp_path, capsys, args):
    run = make_run(tmp_path / "run")
    (run / "ipopt-stage1.log").write_text("log")
    before = {p: p.read_bytes() for p in run.iterdir()}
    code, _, err = run_cli([a.format(run=run) for a in args], capsys)
    assert code == 2 and err.startswith("getup: error: --") and err.count("\n") == 1, err
    assert "--out" in err or "--strip" in err
    assert {p: p.read_bytes() for p in run.iterdir()} == before
    read_run(run)


def test_report_of_several_runs_does_not_replace_a_report_html(tmp_path, monkeypatch, capsys):
    r1, r2 = make_run(tmp_path / "r1"), make_run(tmp_path / "r2")
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    (work / "report.html").write_text("my comparison")
    code, _, err = run_cli(["report", str(r1), str(r2)], capsys)
    assert code == 2 and "--out: report.html exists (use --force to replace it)" in err, err
    code, _, err = run_cli(["report", str(r1), str(r2), "--force"], capsys)
    assert code == 2 and "not a report getup wrote" in err, err
    assert (work / "report.html").read_text() == "my comparison"
    code, out, _ = run_cli(["report", str(r1), str(r2), "--out", "ours.html"], capsys)
    assert code == 0
    code, out, _ = run_cli(["report", str(r1), str(r2), "--out", "ours.html", "--force"],
                           capsys)
    assert code == 0, out


def test_plot_into_a_folder_of_someone_else_is_refused(tmp_path, capsys):
    run = make_run(tmp_path / "run")
    theirs = tmp_path / "theirs"
    theirs.mkdir()
    (theirs / "notes.txt").write_text("mine")
    for extra in ([], ["--force"]):
        code, _, err = run_cli(["plot", str(run), "--out", str(theirs), *extra], capsys)
        assert code == 2 and "is not a figures folder" in err, err
    assert _listing(theirs) == ["notes.txt"]
    code, _, err = run_cli(["plot", str(run), "--out", "/"], capsys)
    assert code == 2 and "--out: /: " in err, err
    code, _, _ = run_cli(["plot", str(run)], capsys)
    assert code == 0
    code, _, err = run_cli(["plot", str(run)], capsys)
    assert code == 2 and "figures exists (use --force" in err
    code, _, _ = run_cli(["plot", str(run), "--force"], capsys)
    assert code == 0


def test_simulate_refuses_an_existing_label_before_any_work(tmp_path, capsys):
    run = make_run(tmp_path / "run")
    sim = make_simulation(run, "qp")
    (sim / "notes.txt").write_text("mine")
    code, _, err = run_cli(["simulate", str(run), "--controller", "qp"], capsys)
    assert code == 2 and "--label: " in err and "exists (use --force" in err, err
    code, _, err = run_cli(["simulate", str(run), "--force"], capsys)
    assert code == 2 and "holds notes.txt, which getup did not write" in err, err
    mc = run / "sim" / "mc-x"
    mc.mkdir()
    (mc / "results.json").write_text('{"format": "getup.mc/1"}')
    code, _, err = run_cli(["simulate", str(run), "--label", "mc-x", "--force"], capsys)
    assert code == 2 and "is not a simulation" in err, err
    assert (mc / "results.json").read_text() == '{"format": "getup.mc/1"}'
    assert (sim / "notes.txt").read_text() == "mine"


def test_solve_force_refuses_a_run_with_simulations_before_the_solve(tmp_path, capsys):
    run = make_run(tmp_path / "run")
    make_simulation(run, "qp")
    code, out, err = run_cli(["solve", "T4", "--N", "30", "--out", str(run), "--force"],
                             capsys)
    assert code == 2 and "sim/ holds simulations of the plan --force would replace" in err
    assert "stage 1" not in out and (run / "sim" / "qp" / "summary.json").is_file()


@pytest.mark.parametrize("name", ["../../evil", ""])
def test_a_task_name_that_is_no_folder_name_is_refused(tmp_path, monkeypatch, capsys, name):
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    task = work / "mine.toml"
    task.write_text(data_path("tasks", "T4.toml").read_text().replace('name = "T4"',
                                                                       f'name = "{name}"'))
    code, out, err = run_cli(["solve", str(task), "--N", "30"], capsys)
    assert code == 2 and "name" in err and err.count("\n") == 1, err
    assert "stage 1" not in out and _listing(tmp_path) == ["a", "a/b", "a/b/mine.toml"]


def test_a_sweep_name_that_is_no_folder_name_is_refused(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    spec = tmp_path / "s.toml"
    spec.write_text('name = "../../evil"\n[base]\ntask = "T4"\nstrategy = "A:F+C:2S"\n')
    code, _, err = run_cli(["sweep", str(spec)], capsys)
    assert code == 2 and "s.toml: name: '../../evil' cannot name a folder" in err, err
    assert os.listdir(tmp_path) == ["s.toml"]


def test_a_huge_sweep_grid_is_counted_before_it_is_expanded(tmp_path, capsys):
    spec = tmp_path / "big.toml"
    values = ", ".join(str(0.01 * (k + 1)) for k in range(100))
    spec.write_text(f'name = "big"\n[base]\ntask = "T4"\nstrategy = "A:F+C:2S"\n[grid]\n'
                    f'"weights.qd" = [{values}]\n"weights.du" = [{values}]\n')
    code, _, err = run_cli(["sweep", str(spec), "--out", str(tmp_path / "out")], capsys)
    assert code == 2 and "grid: 10,000 items (grid 100 x 100), more than 5,000" in err, err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("flags", "text"), [
    (["--repeat", "1000"], "--repeat: 1000 is outside the allowed range [1, 100]"),
    (["--jobs", "100000"], "--jobs: 100000 is outside the allowed range [1, 64]"),
])
def test_bench_counts_have_ceilings(tmp_path, capsys, flags, text):
    code, _, err = run_cli(["bench", "--tasks", "T4", "--out", str(tmp_path / "b"), *flags],
                           capsys)
    assert code == 2 and text in err, err
    assert not (tmp_path / "b").exists()


def test_bench_replaces_only_a_bench_and_only_with_force(tmp_path, capsys):
    out = tmp_path / "b"
    out.mkdir()
    (out / "results.json").write_text('{"format": "getup.bench/1", "cells": []}')
    code, _, err = run_cli(["bench", "--tasks", "T4", "--out", str(out)], capsys)
    assert code == 2 and "exists (use --force to replace it)" in err, err
    (out / "results.json").write_text('{"format": "something else"}')
    code, _, err = run_cli(["bench", "--tasks", "T4", "--out", str(out), "--force"], capsys)
    assert code == 2 and "is not a bench folder" in err, err


def test_solve_force_replaces_the_runs_own_files_and_keeps_the_users(tmp_path, capsys):
    run = tmp_path / "run"
    code, _, _ = run_cli(["solve", "T4", "--N", "30", "--out", str(run), "--quiet"], capsys)
    assert code == 0
    (run / "notes.txt").write_text("mine")
    assert run_cli(["report", str(run)], capsys)[0] == 0
    code, _, err = run_cli(["solve", "T4", "--N", "30", "--out", str(run), "--quiet"], capsys)
    assert code == 2 and err == f"getup: error: --out: {run} exists (use --force to replace it)\n"
    code, _, err = run_cli(["solve", "T4", "--N", "30", "--out", str(run), "--quiet",
                            "--force"], capsys)
    assert code == 0 and "report.html" in err and err.rstrip().endswith("kept: notes.txt"), err
    assert (run / "notes.txt").read_text() == "mine" and not (run / "report.html").exists()
    read_run(run)


def test_bench_cells_have_a_ceiling(tmp_path, capsys):
    strategies = ",".join(f"{f}:{c}:{s}" for f in ("E", "A") for c in ("F", "F+C")
                          for s in ("1S", "2S", "3S-E", "4S-FM", "P-FM", "4S-R"))
    code, _, err = run_cli(["bench", "--strategies", strategies, "--repeat", "53", "--out",
                            str(tmp_path / "b")], capsys)
    assert code == 2 and "4 tasks x 24 strategies x 53 repeats are 5,088 cells, more than 5,000" \
        in err, err
    assert not (tmp_path / "b").exists()
