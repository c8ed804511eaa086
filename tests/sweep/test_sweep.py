"""``getup sweep`` end to end on an embedded LocalCluster: outputs, resume, interruption."""

from __future__ import annotations

import csv
import json

from cli_helpers import run_cli
from getup.io.runs import read_run
from getup.sweep.engine import EngineOptions
from getup.sweep.items import expand
from getup.sweep.journal import Journal
from getup.sweep.run import run_items
from getup.sweep.spec import load_spec


def _csv(path):
    with path.open() as fh:
        return list(csv.DictReader(fh))


def test_a_tiny_sweep_writes_every_output_and_resumes(tiny_spec, tmp_path, capsys):
    out = tmp_path / "sweep"
    code, _stdout, err = run_cli(["sweep", str(tiny_spec), "--out", str(out), "--workers", "2"],
                                capsys)
    assert code == 0, err
    record = json.loads((out / "sweep.json").read_text())
    assert record["format"] == "getup.sweep/1"
    assert (record["n"], record["done"], record["failed"]) == (2, 2, 0)
    assert record["engine"]["kind"] == "dask" and record["engine"]["workers"] == 2
    assert record["engine"]["scheduler"].startswith("tcp://127.0.0.1:")
    assert record["spec"]["name"] == "tiny" and record["wall_s"] > 0
    rows = _csv(out / "results.csv")
    assert list(rows[0])[:8] == ["key", "status", "success", "check", "iterations", "wall_s",
                                 "objective", "run"]
    assert [r["contact.mu"] for r in rows] == ["0.9", "1.0"]
    for row in rows:
        assert row["status"] == "Solve_Succeeded" and row["success"] == "True"
        assert row["check"] == "pass" and row["poses_recomputed"] == "True"
        run = read_run(out / row["run"])
        assert run.summary["contact"]["mu"] == float(row["contact.mu"])
        assert run.summary["q_start"] != [0.0] * 5
        assert int(row["iterations"]) == run.summary["iterations"]
    html = (out / "report.html").read_text()
    assert html.startswith("<!DOCTYPE html>") and "contact.mu" in html
    assert "http://" not in html and "https://" not in html and "<script" not in html
    assert "report.html" in html  # the worst item's own report is linked
    assert "2 to run" in err
    # the same command again: everything from the journal, nothing solved
    lines = (out / "journal.jsonl").read_text()
    code, _, err = run_cli(["sweep", str(tiny_spec), "--out", str(out)], capsys)
    assert code == 0 and "0 run now, 2 from the journal" in err
    assert (out / "journal.jsonl").read_text() == lines
    assert _csv(out / "results.csv") == rows


def test_an_interrupted_client_keeps_its_rows_and_the_next_run_does_the_rest(tmp_path, spec_of):
    spec = load_spec(spec_of([0.7, 0.8, 0.9]))
    items = expand(spec)
    out = tmp_path / "sweep"
    seen = []

    def ctrl_c_after_the_first(row):
        seen.append(row["key"])
        raise KeyboardInterrupt  # as a Ctrl-C in the client's loop

    first = run_items(items, out, EngineOptions(workers=1), on_row=ctrl_c_after_the_first)
    assert first.interrupted and first.ran == 1
    assert list(Journal(out).read()) == seen
    second = run_items(items, out, EngineOptions(workers=2))
    assert not second.interrupted and second.resumed == 1 and second.ran == 2
    assert set(second.rows) == {i.key for i in items}
    # every item ran to an IPOPT status of its own (one of the three ends infeasible under
    # the pinned numerics), and its run folder is there
    assert all(r["status"] in ("Solve_Succeeded", "Infeasible_Problem_Detected")
               and (out / r["run"] / "summary.json").is_file() for r in second.rows.values())


def test_retry_failed_runs_only_the_failures(tmp_path, capsys, spec_of):
    path = spec_of([0.9])
    out = tmp_path / "sweep"
    code, _, _ = run_cli(["sweep", str(path), "--out", str(out), "--timeout", "0.3"], capsys)
    assert code == 0
    (row,) = _csv(out / "results.csv")
    assert row["status"] == "timeout" and row["success"] == "False" and row["check"] == "none"
    assert "killed after the 0.3 s timeout" in (out / row["log"]).read_text()
    code, _, err = run_cli(["sweep", str(path), "--out", str(out)], capsys)
    assert "0 run now, 1 from the journal" in err  # a failure is a row: not run again
    code, _, err = run_cli(["sweep", str(path), "--out", str(out), "--retry-failed"], capsys)
    assert code == 0 and "1 run now" in err
    (row,) = _csv(out / "results.csv")
    assert row["status"] == "Solve_Succeeded" and row["check"] == "pass"


def test_an_unreachable_scheduler_is_one_line_and_exit_2(tiny_spec, tmp_path, capsys):
    import socket

    with socket.socket() as s:  # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    out = tmp_path / "sweep"
    code, _, err = run_cli(["sweep", str(tiny_spec), "--out", str(out), "--scheduler",
                            f"tcp://127.0.0.1:{port}"], capsys)
    assert code == 2 and len(err.splitlines()) == 1
    assert "--scheduler" in err and "cannot reach" in err
    assert not out.exists()  # nothing written
    code, _, err = run_cli(["sweep", str(tiny_spec), "--out", str(out), "--scheduler",
                            "127.0.0.1"], capsys)
    assert code == 2 and "--scheduler" in err and "HOST:PORT" in err and not out.exists()


def test_a_folder_of_something_else_is_refused(tiny_spec, tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("keep")
    code, _, err = run_cli(["sweep", str(tiny_spec), "--out", str(out)], capsys)
    assert code == 2 and "--out" in err and (out / "notes.txt").read_text() == "keep"


def test_a_simulate_table_plays_every_solved_plan(tmp_path, spec_of, capsys):
    spec = spec_of([1.0])
    spec.write_text(spec.read_text() + '[simulate]\ncontroller = "open"\n')
    out = tmp_path / "sweep"
    code, _, err = run_cli(["sweep", str(spec), "--out", str(out), "--workers", "1"], capsys)
    assert code == 0, err
    (row,) = _csv(out / "results.csv")
    assert row["check"] == "pass"
    summary = json.loads((out / row["run"] / "sim" / "open" / "summary.json").read_text())
    assert summary["format"] == "getup.sim/1" and summary["controller"]["kind"] == "open"
    fall = summary["fall"]
    assert row["simulation"] == (f"fall ({fall['kind']}) at {fall['t']:.2f} s" if fall else
                                 f"ok (max error {summary['max_error']:.3f} rad)")


def test_a_fallback_items_row_says_what_each_plan_gave():
    from getup.sweep.worker import plans_text, row_of

    results = [{"plan": "2S", "status": "Infeasible_Problem_Detected", "success": False},
               {"plan": "3S-E", "status": "Solve_Succeeded", "success": True},
               {"plan": "4S-FM", "status": "not run", "success": False}]
    summary = {"success": True, "iterations": 900, "wall_s": 30.0,
               "stages": [{"status": "Solve_Succeeded", "objective": 1.0, "iterations": 12}],
               "strategy": {"stages": "2S-R", "portfolio": {"plans": ["2S", "3S-E", "4S-FM"],
                                                            "rule": "fallback",
                                                            "winner": "3S-E",
                                                            "results": results}}}
    item = {"key": "k", "run": "runs/x"}
    row = row_of(item, 0, {"check_passed": True}, summary, 31.0)
    assert row["plans"] == ("2S: Infeasible_Problem_Detected, 3S-E*: Solve_Succeeded, "
                            "4S-FM: not run")
    assert row["success"] and row["status"] == "Solve_Succeeded" and row["iterations"] == 900
    assert plans_text({"strategy": {"stages": "2S"}}) == "" and plans_text(None) == ""


def test_a_second_ctrl_c_during_the_hand_over_is_ignored(tmp_path, spec_of, monkeypatch):
    """``timeout -s INT`` signals the process and then its group: the second SIGINT comes
    while the client cancels the rest; it must not cut the hand-over short."""
    import os
    import signal
    import time

    from distributed import Client

    spec = load_spec(spec_of([0.7, 0.8]))
    items = expand(spec)
    cancel = Client.cancel

    def cancel_under_a_second_sigint(self, *args, **kwargs):
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.2)  # the handler runs here, between bytecodes
        return cancel(self, *args, **kwargs)

    monkeypatch.setattr(Client, "cancel", cancel_under_a_second_sigint)

    def ctrl_c(row):
        raise KeyboardInterrupt

    result = run_items(items, tmp_path / "sweep", EngineOptions(workers=1), on_row=ctrl_c)
    assert result.interrupted and result.ran == 1
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # restored
