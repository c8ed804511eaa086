"""Every reader refuses what ``getup check`` refuses: one check of a run folder, in io/.

Each tampering of a synthetic run folder is refused by :func:`read_run` with a
RunFormatError naming the file, and by each command that reads runs with one line and
exit 2, nothing written.
"""

from __future__ import annotations

import dataclasses
import json
import shutil

import numpy as np
import pytest

from cli_helpers import run_cli
from getup.io.runs import RunFormatError, as_run, read_run
from viz_fixtures import make_run


def _summary(run, **changes):
    path = run / "summary.json"
    s = json.loads(path.read_text())
    s.update(changes)
    path.write_text(json.dumps(s))


def _npz(run, name, **changes):
    with np.load(run / name) as data:
        arrays = {k: data[k] for k in data.files}
    for key, change in changes.items():
        arrays[key] = change(arrays[key])
    np.savez(run / name, **arrays)


def _swap(t):
    t = t.copy()
    t[3], t[4] = t[4], t[3]
    return t


def _truncate(path):
    data = path.read_bytes()
    path.write_bytes(data[:len(data) // 2])


def _multipliers(run, N=12, **changes):
    arrays = {"format": np.array("getup.multipliers/1"), "lam_g": np.zeros((N, 3)),
              "lam_g_extra": np.zeros(0), "lam_q": np.zeros((N, 5)),
              "rows": np.array(["defect", "foot", "law"]), "T": np.array(2.0),
              "h": np.array(2.0 / N), "weight": np.array(700.0), "f0": np.array(200.0)}
    arrays.update(changes)
    np.savez(run / "multipliers.npz", **arrays)


def _folder_for(run, name):
    (run / name).unlink()
    (run / name).mkdir()


TAMPERINGS = {
    "T NaN": (lambda r: _summary(r, T=float("nan")), "T: nan is not a positive number"),
    "T negative": (lambda r: _summary(r, T=-2.0), "T: -2.0 is not a positive number"),
    "T of a million seconds": (lambda r: _summary(r, T=1e6),
                               "T: 1e+06 is outside the allowed range (0, 60] s"),
    "t backwards": (lambda r: _npz(r, "trajectory.npz", t=_swap),
                    "t: does not strictly increase"),
    "t shifted": (lambda r: _npz(r, "trajectory.npz", t=lambda t: t + 1.0), "starts at 1 s"),
    "t short of T": (lambda r: _npz(r, "trajectory.npz", t=lambda t: 0.5 * t),
                     "ends at 1 s, not at the horizon"),
    "warm t backwards": (lambda r: _npz(r, "warmstart.npz", t=lambda t: t[::-1].copy()),
                         "warmstart.npz: t: starts at 2 s"),
    "truncated trajectory": (lambda r: _truncate(r / "trajectory.npz"), "not a readable .npz"),
    "truncated multipliers": (lambda r: (_multipliers(r), _truncate(r / "multipliers.npz")),
                              "multipliers.npz: not a readable .npz"),
    "foreign multipliers": (lambda r: _multipliers(r, format=np.array("other/1")),
                            "multipliers.npz: unknown format 'other/1'"),
    "misshapen multipliers": (lambda r: _multipliers(r, lam_g=np.zeros((5, 3))),
                              "'lam_g' has shape"),
    "summary a folder": (lambda r: _folder_for(r, "summary.json"), "is a folder, not a JSON"),
    "trajectory a folder": (lambda r: _folder_for(r, "trajectory.npz"), "is a folder, not a"),
    "pickled array": (lambda r: np.savez(r / "trajectory.npz",
                                         **{k: np.array([{"a": 1}] * 3, dtype=object)
                                            for k in ("t", "q")}),
                      "not a readable .npz"),
    "four-joint pose": (lambda r: _summary(r, q_start=[0.1, 0.2, 0.3, 0.4]),
                        "q_start: expected a list of 5 numbers"),
    "negative mass": (lambda r: _summary(r, model={**json.loads((r / "summary.json")
                                                                .read_text())["model"],
                                                   "m": [-1, 1, 1, 1, 1]}),
                      r"model.m[0]: -1 is outside"),
    "strategy a string": (lambda r: _summary(r, strategy="A:F+C:2S"),
                          "strategy: expected an object"),
    "stages of strings": (lambda r: _summary(r, stages=["2S"]), "stages[0]: expected an object"),
    "success a word": (lambda r: _summary(r, success="yes"), "success: expected true or false"),
    "contact set 0..": (lambda r: _summary(r, active_contacts=[0, 9]),
                        "active_contacts: expected distinct contact numbers"),
    "bounds of text": (lambda r: _summary(r, bounds={"u_max": "big"}), "bounds.u_max"),
    "a list for JSON": (lambda r: (r / "summary.json").write_text("[1, 2]"),
                        "expected a JSON object"),
}


@pytest.fixture(scope="module")
def good_run(tmp_path_factory):
    return make_run(tmp_path_factory.mktemp("good") / "run", N=12, T=2.0,
                    bounds={"u_max": [150.0, 200.0, 200.0, 60.0, 40.0]})


@pytest.fixture(params=sorted(TAMPERINGS))
def tampered(request, good_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(good_run, run)
    edit, words = TAMPERINGS[request.param]
    edit(run)
    return run, words


def test_read_run_refuses_each_tampering(tampered):
    run, words = tampered
    with pytest.raises(RunFormatError) as caught:
        read_run(run)
    assert words in str(caught.value)


@pytest.mark.parametrize("command", [["check"], ["plot"], ["animate"], ["report"],
                                     ["simulate"], ["solve", "T1", "--warm-start"]])
def test_every_reader_refuses_it_in_one_line(tampered, tmp_path, capsys, command):
    run, words = tampered
    before = sorted(p.name for p in run.iterdir())
    args = [*command, str(run)]
    if command[0] == "solve":
        args += ["--out", str(tmp_path / "new"), "--quiet"]
    code, _, err = run_cli(args, capsys)
    assert code == 2, err
    assert err.startswith("getup: error: ") and len(err.strip().splitlines()) == 1, err
    assert words in err, err
    assert sorted(p.name for p in run.iterdir()) == before  # nothing written
    assert not (tmp_path / "new").exists()


def test_a_run_in_memory_is_checked_as_a_folder_is(good_run):
    from getup.check import SummaryError, check_run

    run = read_run(good_run)
    assert as_run(run) is run and as_run(str(good_run)).N == run.N
    assert check_run(str(good_run)) and check_run(good_run)  # a path, str or Path
    bad = dataclasses.replace(run, summary={**run.summary, "T": float("inf")})
    with pytest.raises(SummaryError, match="T: inf is not a positive number"):
        check_run(bad)
    backwards = dataclasses.replace(run, traj={**run.traj, "t": run.traj["t"][::-1]})
    with pytest.raises(RunFormatError, match="t: starts at 2 s"):
        check_run(backwards)
    for wrong in (42, None, ["run"]):
        with pytest.raises(RunFormatError, match="not a run folder"):
            check_run(wrong)


def test_a_run_written_is_a_run_read(good_run, tmp_path):
    from getup.io.runs import write_run

    run = read_run(good_run)
    with pytest.raises(RunFormatError, match="T: nan"):
        write_run(tmp_path / "new", {**run.summary, "T": float("nan")}, run.traj, run.warm)
    backwards = {**run.traj, "t": _swap(run.traj["t"])}
    with pytest.raises(RunFormatError, match="does not strictly increase"):
        write_run(tmp_path / "new", run.summary, backwards, run.warm)
    assert not (tmp_path / "new").exists()


def _neighbour(run):
    import getup

    task = getup.load_task("T1")
    return getup.load_neighbour(run, task, getup.load_model(), "A", task.active_contacts)


LIBRARY_READERS = {
    "read_run": read_run,
    "check_run": lambda run: __import__("getup").check_run(run),
    "simulate": lambda run: __import__("getup").simulate(run, "open"),
    "setup_simulation": lambda run: __import__("getup").setup_simulation(run, "open"),
    "run_montecarlo": lambda run: __import__("getup").run_montecarlo(run, "open", n=1),
    "load_neighbour": _neighbour,
}
"""Every library call that reads a run folder, by name: each refuses a tampered folder with
a RunFormatError, and load_neighbour with a ConfigError naming its argument (the run to
re-plan from is an argument: ``--warm-start`` on the command line), in the same words."""


@pytest.mark.parametrize("reader", sorted(LIBRARY_READERS))
def test_every_library_reader_refuses_it_with_the_same_error(tampered, reader):
    from getup.io.records import ConfigError

    run, words = tampered
    before = sorted(p.name for p in run.iterdir())
    with pytest.raises((RunFormatError, ConfigError)) as caught:
        LIBRARY_READERS[reader](run)
    if reader == "load_neighbour":
        assert caught.type is ConfigError and caught.value.field == "warm_start"
    else:
        assert isinstance(caught.value, RunFormatError)
    assert words in str(caught.value)
    assert sorted(p.name for p in run.iterdir()) == before  # nothing written
