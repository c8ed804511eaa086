"""Where a run folder may go, and command-line values: refused before any solve, exit 2."""

import os

import pytest

from getup.io.outputs import RUN, check_output
from getup.io.records import ConfigError, data_path
from getup.io.runs import RunDestinationError, read_run, write_run
from getup.io.task import load_task
from viz_fixtures import make_run


def test_write_run_replaces_runs_not_other_folders(tmp_path):
    run = make_run(tmp_path / "run")
    got = read_run(run)
    write_run(run, got.summary, got.traj, got.warm, force=True)  # a run folder: replaced
    other = tmp_path / "other"
    other.mkdir()
    (other / "notes.txt").write_text("keep")
    with pytest.raises(RunDestinationError, match="is not a run folder"):
        write_run(other, got.summary, got.traj, got.warm, force=True)
    assert (other / "notes.txt").read_text() == "keep"


def test_run_folders_follow_the_umask(tmp_path):
    mask = os.umask(0o022)
    try:
        run = make_run(tmp_path / "run")
    finally:
        os.umask(mask)
    assert run.stat().st_mode & 0o777 == 0o755


def test_override_values_are_blamed_on_the_override():
    with pytest.raises(ConfigError, match=r"^N: -3 is outside .* \(given as an override\)"):
        load_task("T1", ["N=-3"])
    with pytest.raises(ConfigError, match=r"^bounds\.u_max: .*given as an override"):
        load_task("T1", ["bounds.u_max=[1, 2]"])


def test_a_copy_must_not_take_a_shipped_name(tmp_path):
    mine = tmp_path / "my_task.toml"
    mine.write_text(data_path("tasks", "T1.toml").read_text())
    with pytest.raises(ConfigError, match="name: 'T1' is the name of a shipped task"):
        load_task(str(mine))
    mine.write_text(mine.read_text().replace('name = "T1"', 'name = "mine"'))
    assert load_task(str(mine)).name == "mine"
    assert load_task(str(data_path("tasks", "T1.toml"))).name == "T1"  # the shipped file itself


def test_a_symlink_to_a_run_folder_replaces_the_folder(tmp_path):
    run = make_run(tmp_path / "runA")
    link = tmp_path / "linkA"
    link.symlink_to(run)
    assert check_output(link, RUN, force=True) == run.resolve()


def _edit_npz(path, **changes):
    import numpy as np

    with np.load(path) as data:
        arrays = {k: data[k] for k in data.files}
    for key, value in changes.items():
        if value is None:
            del arrays[key]
        else:
            arrays[key] = value(arrays[key])
    np.savez(path, **arrays)


@pytest.mark.parametrize(("edit", "message"), [
    (lambda run: _edit_npz(run / "trajectory.npz", q=lambda a: a[:-1]), r"'q' has shape"),
    (lambda run: _edit_npz(run / "trajectory.npz", u=lambda a: a * float("nan")),
     r"'u' holds non-finite"),
    (lambda run: _edit_npz(run / "trajectory.npz", fc=None), r"'fc' is missing"),
    (lambda run: _edit_npz(run / "warmstart.npz", P=lambda a: a[:, :3]), r"warmstart.npz.*'P'"),
])
def test_read_run_refuses_wrong_arrays(tmp_path, edit, message):
    from getup.io.runs import RunFormatError

    run = make_run(tmp_path / "run")
    edit(run)
    with pytest.raises(RunFormatError, match=message):
        read_run(run)


@pytest.mark.parametrize(("key", "value", "message"), [
    ("stages", None, "missing keys stages"), ("N", 0, "N must be a positive integer"),
    ("N", True, "N must be a positive integer"), ("N", "30", "N must be a positive integer"),
])
def test_read_run_refuses_a_wrong_summary(tmp_path, key, value, message):
    import json

    from getup.io.runs import RunFormatError

    run = make_run(tmp_path / "run")
    path = run / "summary.json"
    summary = json.loads(path.read_text())
    if value is None:
        del summary[key]
    else:
        summary[key] = value
    path.write_text(json.dumps(summary))
    with pytest.raises(RunFormatError, match=message):
        read_run(run)


def test_write_run_refuses_bad_arrays_and_an_existing_folder_without_force(tmp_path):
    import numpy as np

    from getup.io.runs import RunFormatError

    got = read_run(make_run(tmp_path / "run"))
    bad = {**got.traj, "u": got.traj["u"] * np.nan}
    with pytest.raises(RunFormatError, match="non-finite"):
        write_run(tmp_path / "new", got.summary, bad, got.warm)
    assert not (tmp_path / "new").exists()
    with pytest.raises(RunDestinationError, match="exists"):
        write_run(tmp_path / "run", got.summary, got.traj, got.warm)


def test_an_input_deeper_inside_the_folder_is_protected(tmp_path):
    run = make_run(tmp_path / "runA")
    (run / "sub").mkdir()
    mine = run / "sub" / "mine.toml"
    mine.write_text("")
    with pytest.raises(RunDestinationError, match="an input of this command"):
        check_output(run, RUN, force=True, inputs=(mine,))


def test_an_unwritable_place_is_refused(tmp_path, monkeypatch):
    import tempfile

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(tempfile, "mkdtemp", refuse)
    with pytest.raises(RunDestinationError, match="cannot write in"):
        check_output(tmp_path / "new", RUN)


@pytest.mark.parametrize(("change", "message"), [
    ({"N": "30"}, "N must be a positive integer, got '30'"),
    ({"N": 30.0}, "N must be a positive integer, got 30.0"),
    ({"format": "other/9"}, "only getup.run/1 is written"),
])
def test_write_run_writes_only_what_read_run_reads(tmp_path, change, message):
    from getup.io.runs import RunFormatError

    got = read_run(make_run(tmp_path / "run"))
    with pytest.raises(RunFormatError, match=message):
        write_run(tmp_path / "new", {**got.summary, **change}, got.traj, got.warm)
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize("name", ["../escaped.txt", "logs/a.log", "trajectory.npz", ".."])
def test_write_run_keeps_extra_files_inside_the_folder_and_apart(tmp_path, name):
    from getup.io.runs import RunFormatError

    got = read_run(make_run(tmp_path / "run"))
    with pytest.raises(RunFormatError, match="not a file name of its own"):
        write_run(tmp_path / "new", got.summary, got.traj, got.warm, texts={name: "x"})
    assert not (tmp_path / "new").exists() and not (tmp_path / "escaped.txt").exists()
    warm = {k: v for k, v in got.warm.items() if k != "P"}
    with pytest.raises(RunFormatError, match="'P' is missing"):
        write_run(tmp_path / "new", got.summary, got.traj, warm)


def test_a_value_where_a_table_belongs_is_a_config_error(tmp_path):
    from getup.model.params import load_contact

    bad = tmp_path / "contact.toml"
    bad.write_text("nominal = 3\n")
    with pytest.raises(ConfigError, match="nominal: expected a table, got 3"):
        load_contact("nominal", bad)
