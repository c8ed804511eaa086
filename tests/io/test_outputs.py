"""Every destination through one check (io/outputs.py): nothing of a user's replaced, --force
replaces only getup's own output of the same kind, a run folder keeps a user's files."""

from __future__ import annotations

import json

import pytest

from getup.io.limits import check_name
from getup.io.outputs import (
    FIGURES,
    MONTECARLO,
    REPORT,
    RUN,
    SIMULATION,
    animation,
    check_output,
    marked,
)
from getup.io.records import ConfigError
from getup.io.runs import RunDestinationError, read_run, write_run
from getup.io.sims import write_montecarlo
from viz_fixtures import make_run, make_simulation


def test_a_file_output_keeps_its_suffix_so_no_run_input_is_taken(tmp_path):
    run = make_run(tmp_path / "run")
    for name in ("summary.json", "trajectory.npz", "warmstart.npz", "ipopt-stage1.log"):
        with pytest.raises(RunDestinationError, match=r"a report is written to a \.html or"):
            check_output(run / name, REPORT, force=True)
        with pytest.raises(RunDestinationError, match=r"an HTML animation is written to a"):
            check_output(run / name, animation("html"), force=True)
    read_run(run)


def test_an_existing_file_needs_force_and_getups_mark(tmp_path):
    mine = tmp_path / "report.html"
    mine.write_text("<html>my own notes</html>")
    with pytest.raises(RunDestinationError, match=r"exists \(use force=True to replace it\)"):
        check_output(mine, REPORT)
    with pytest.raises(RunDestinationError, match="not a report getup wrote"):
        check_output(mine, REPORT, force=True)
    ours = tmp_path / "ours.html"
    ours.write_text('<head><meta name="generator" content="made by getup"></head>')
    assert marked(ours) and check_output(ours, REPORT, force=True) == ours.resolve()


def test_force_on_a_run_keeps_the_users_files_and_drops_stale_views(tmp_path):
    run = make_run(tmp_path / "run")
    old = read_run(run)
    (run / "notes.txt").write_text("mine")
    (run / "data").mkdir()
    (run / "data" / "x.csv").write_text("1,2")
    (run / "figures").mkdir()
    (run / "figures" / "angles.png").write_bytes(b"png")
    (run / "report.html").write_text('<meta name="generator" content="made by getup">')
    (run / "animation.gif").write_bytes(b"GIF89a, no mark")  # getup's view before the mark
    (run / "talk.gif").write_bytes(b"GIF89a, no mark")  # not a view's name: the user's
    with pytest.raises(RunDestinationError, match="exists"):
        write_run(run, old.summary, old.traj, old.warm)
    write_run(run, dict(old.summary, task="again"), old.traj, old.warm, force=True)
    assert read_run(run).summary["task"] == "again"
    assert (run / "notes.txt").read_text() == "mine" and (run / "data" / "x.csv").exists()
    assert (run / "talk.gif").read_bytes() == b"GIF89a, no mark"
    for view in ("figures", "report.html", "animation.gif"):
        assert not (run / view).exists(), view
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no stray temp folder


def test_force_on_a_run_with_simulations_is_refused(tmp_path):
    run = make_run(tmp_path / "run")
    make_simulation(run, "qp")
    old = read_run(run)
    with pytest.raises(RunDestinationError, match=r"sim/ holds simulations .* \(qp\)"):
        write_run(run, old.summary, old.traj, old.warm, force=True)
    assert (run / "sim" / "qp" / "summary.json").is_file()


def test_a_folder_of_someone_else_is_never_replaced(tmp_path):
    theirs = tmp_path / "theirs"
    theirs.mkdir()
    (theirs / "thesis.tex").write_text("data")
    for kind in (RUN, FIGURES, SIMULATION, MONTECARLO):
        with pytest.raises(RunDestinationError, match=f"is not a {kind.name}"):
            check_output(theirs, kind, force=True)
    empty = tmp_path / "empty"
    empty.mkdir()
    assert check_output(empty, FIGURES) == empty.resolve()  # nothing to lose


def test_a_simulation_label_is_replaced_only_by_its_own_kind(tmp_path):
    run = make_run(tmp_path / "run")
    sim = make_simulation(run, "qp")
    with pytest.raises(RunDestinationError, match="exists"):
        make_simulation(run, "qp")
    make_simulation(run, "qp", force=True)
    (sim / "notes.txt").write_text("mine")
    with pytest.raises(RunDestinationError, match=r"holds notes\.txt, which getup did not"):
        make_simulation(run, "qp", force=True)
    assert (sim / "notes.txt").read_text() == "mine"
    results = {k: None for k in ("run", "controller", "n", "seed", "kick", "success_rate",
                                 "ci95", "success_rate_recoverable", "samples", "wall_s",
                                 "provenance")}
    mc = write_montecarlo(run / "sim" / "mc-qp", results)
    with pytest.raises(RunDestinationError, match="is not a simulation"):
        make_simulation(run, "mc-qp", force=True)
    assert json.loads((mc / "results.json").read_text())["format"] == "getup.mc/1"
    with pytest.raises(RunDestinationError, match="is not a Monte Carlo"):
        write_montecarlo(sim, results, force=True)


@pytest.mark.parametrize("name", ["../../evil", "", "a/b", ".hidden", "x" * 101, 7])
def test_a_name_from_a_file_is_checked_where_it_becomes_a_folder(name):
    with pytest.raises(ConfigError, match="cannot name a folder"):
        check_name(name, "mine.toml: name")
    assert check_name("T1-mine_2.0+x", "name") == "T1-mine_2.0+x"


def test_a_sweep_resumes_only_a_sweep_folder(tmp_path):
    from getup.io.outputs import SWEEP

    out = tmp_path / "s"
    out.mkdir()
    (out / "journal.jsonl").write_text("")
    assert check_output(out, SWEEP) == out.resolve()  # resumed, no force needed
    (out / "results.json").write_text('{"format": "getup.bench/1"}')
    with pytest.raises(RunDestinationError, match="is a bench folder, not a sweep folder"):
        check_output(out, SWEEP)


def test_no_run_folder_takes_the_place_of_a_runs_own_entry(tmp_path):
    run = make_run(tmp_path / "run")
    for name in ("figures", "sim", "report.html"):
        with pytest.raises(RunDestinationError, match="name of a run folder's own entry"):
            check_output(run / name, RUN)
    assert check_output(run / "variant", RUN) == (run / "variant").resolve()


def test_poses_are_written_whole_or_not_at_all(tmp_path, monkeypatch):
    from getup.io import outputs
    from getup.io.records import data_path
    from getup.io.task import write_poses

    task = tmp_path / "mine.toml"
    text = data_path("tasks", "T4.toml").read_text()
    task.write_text(text)

    def broken(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(outputs.os, "replace", broken)
    with pytest.raises(OSError, match="disk full"):
        write_poses(task, [0.1] * 5, [0.2] * 5)
    assert task.read_text() == text and sorted(p.name for p in tmp_path.iterdir()) == [
        "mine.toml"]
    monkeypatch.undo()
    write_poses(task, [0.1] * 5, [0.2] * 5)
    assert "q_start = [0.100000, 0.100000" in task.read_text()
