"""``getup simulate``: bad input is one line and exit 2, before anything is compiled or written."""

from __future__ import annotations

import pytest

from cli_helpers import run_cli


@pytest.mark.parametrize(("flags", "text"), [
    (["--controller", "pid"], "--controller: 'pid' is not one of open, tvlqr, qp"),
    (["--dt", "-0.005"], "--dt: -0.005 s is outside the allowed range [0.0005, 0.02]"),
    (["--dt", "0.1"], "--dt: 0.1 s is outside the allowed range"),
    (["--samples", "0"], "--samples: 0 is outside the allowed range [1, 10,000]"),
    (["--samples", "100000000"], "--samples: 100000000 is outside the allowed range [1, 10,000]"),
    (["--samples", "3", "--kick", "-1"], "--kick: -1 rad/s must be a number >= 0"),
    (["--samples", "3", "--kick", "nan"], "--kick: nan rad/s must be a number >= 0"),
    (["--samples", "3", "--seed", "-1"], "--seed: -1 must be an integer >= 0"),
    (["--samples", "3", "--jobs", "0"], "--jobs: 0 is outside the allowed range [1, 64]"),
    (["--samples", "3", "--jobs", "1000"], "--jobs: 1000 is outside the allowed range [1, 64]"),
    (["--label", "../x"], "--label: '../x' is not a folder name"),
])
def test_bad_flags_exit_2_with_one_line_and_write_nothing(synthetic_run_dir, capsys, flags,
                                                          text):
    code, _, err = run_cli(["simulate", str(synthetic_run_dir), *flags], capsys)
    assert code == 2 and text in err and len(err.strip().splitlines()) == 1, err
    assert not (synthetic_run_dir / "sim").exists()


def test_a_folder_that_is_not_a_run_exits_2(tmp_path, capsys):
    code, _, err = run_cli(["simulate", str(tmp_path / "nowhere")], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "nowhere" in err
    (tmp_path / "empty").mkdir()
    code, _, err = run_cli(["simulate", str(tmp_path / "empty")], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1 and "summary.json" in err
    assert not (tmp_path / "empty" / "sim").exists()


def test_the_default_step_is_one_value(capsys):
    """The help text and a sweep's [simulate] table state the library's default step."""
    from getup.sim import DT
    from getup.sweep.spec import Simulate

    _code, out, _ = run_cli(["simulate", "--help"], capsys)
    assert f"(default {DT:g})" in " ".join(out.split()) and Simulate().dt == DT == 0.0025


def test_a_failed_simulation_names_the_rule_it_broke(synthetic_run_dir, capsys, monkeypatch):
    from getup.sim import simulate as sim

    assert sim.failed_rules(1.0084, 0.001, 0.01, 0.02) == ["max error 1.0084 rad >= 0.3 rad"]
    assert sim.failed_rules(0.1, 0.05, 0.2, 0.02) == [
        "final error 0.0500 rad > the goal box 0.02 rad", "final rate 0.2000 rad/s >= 0.1 rad/s"]
    assert sim.failed_rules(0.1, 0.01, 0.01, 0.02) == []
    summary = {"controller": {"kind": "qp"}, "success": False, "fall": None,
               "failed_rules": sim.failed_rules(1.0084, 0.001, 0.01, 0.02),
               "max_error": 1.0084, "divergence_t": 1.2, "wall_s": 0.5}
    monkeypatch.setattr(sim, "simulate", lambda *a, **k: summary)
    code, out, _ = run_cli(["simulate", str(synthetic_run_dir)], capsys)
    assert code == 1
    assert out.startswith("qp: FAILED (max error 1.0084 rad >= 0.3 rad), no fall, "), out


def test_the_command_and_setup_simulation_give_the_same_simulation(synthetic_run_dir, tmp_path,
                                                                   capsys):
    """``getup simulate`` is ``getup.setup_simulation(...).simulate()``: bitwise the same
    arrays, the same summary (but for the seconds) and the same lines."""
    import json
    import shutil

    import numpy as np

    import getup

    run = tmp_path / "run"
    shutil.copytree(synthetic_run_dir, run)
    summary = json.loads((run / "summary.json").read_text())
    (run / "summary.json").write_text(json.dumps({**summary, "goal_tol": 0.05}))
    code, out, _ = run_cli(["simulate", str(run), "--controller", "open", "--label", "cli"],
                           capsys)
    setup = getup.setup_simulation(run, "open", label="api")
    result = setup.simulate()
    assert setup.folder == run / "sim" / "api" and code == setup.exit_code(result)
    lines = [line.replace("/api", "/cli") for line in setup.lines(result)]
    assert [line.split(", ")[:-1] for line in out.splitlines()] == \
           [line.split(", ")[:-1] for line in lines]  # the seconds apart
    with np.load(run / "sim" / "cli" / "simulation.npz") as a, \
            np.load(run / "sim" / "api" / "simulation.npz") as b:
        assert a.files == b.files
        assert all(a[k].tobytes() == b[k].tobytes() for k in a.files)
    summaries = [json.loads((run / "sim" / label / "summary.json").read_text())
                 for label in ("cli", "api")]
    for s in summaries:
        del s["wall_s"], s["provenance"], s["timing"]
    assert summaries[0] == summaries[1]
