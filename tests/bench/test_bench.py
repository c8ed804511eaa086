"""``getup bench``: small real benches (T3, N = 20) into tmp_path, failing cells, bad input."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from getup import cli
from getup.bench.cells import make_config, parse_column
from getup.bench.paper import load_bench_data
from getup.bench.results import BENCH_FORMAT
from getup.check import check_run
from getup.io.records import ConfigError
from getup.io.runs import read_run

SMALL = ["--tasks", "T3", "--set", "N=20", "--jobs", "2"]
COLUMNS = ("A:F+C:2S", "A:F+C:1S")
FORMAT_KEYS = {"task", "strategy", "run", "success", "status", "iterations", "wall_s",
             "total_wall_s", "eval_s", "paper"}
TINY_PLAN = """name = "tiny"
description = "One dynamic stage stopped after 3 IPOPT iterations."

[[stages]]
name = "dynamic"
model = "dynamic"
contact = "nominal"
max_iter = 3
"""


def _bench(out: Path, *args: str) -> tuple[int, dict]:
    code = cli.main(["bench", *args, "--out", str(out)])
    return code, json.loads((out / "results.json").read_text())


def _md_rows(out: Path) -> list[str]:
    """The rows of table.md's main table (the first table of the file)."""
    table = (out / "table.md").read_text().split("\n\n")[1]
    return [line for line in table.splitlines() if line.startswith("| T")]


@pytest.fixture(scope="module")
def small(tmp_path_factory) -> tuple[Path, int, dict]:
    """T3 x {A:F+C:2S, A:F+C:1S} at N = 20, twice each, no reports."""
    out = tmp_path_factory.mktemp("bench")
    code, results = _bench(out, *SMALL, "--strategies", ",".join(COLUMNS), "--repeat", "2",
                           "--no-reports")
    return out, code, results


def test_results_json_has_the_spec_format_and_exactly_the_cells(small):
    _, code, results = small
    assert code == 0
    assert results["format"] == BENCH_FORMAT == "getup.bench/1"
    assert {"format", "cells", "wall_s", "jobs", "provenance"} <= set(results)
    assert results["jobs"] == 2 and results["wall_s"] > 0
    assert [(c["task"], c["column"]) for c in results["cells"]] == [("T3", k) for k in COLUMNS]
    for cell, stages in zip(results["cells"], ("2S", "1S")):
        assert FORMAT_KEYS <= set(cell)
        assert cell["strategy"] == {"forces": "A", "contacts": "F+C", "stages": stages}
        n = 2 if stages == "2S" else 1
        assert len(cell["iterations"]) == len(cell["wall_s"]) == n
        tw = cell["total_wall_s"]
        assert 0 < tw["min"] <= tw["median"] <= tw["max"]
        assert tw["median"] >= 0.9 * sum(cell["wall_s"])
        assert 0 < cell["eval_s"] < sum(cell["solve_s"])
    assert results["provenance"]["casadi"] and results["provenance"]["ipopt"]


def test_each_cell_run_is_a_valid_run_folder_matching_the_cell(small):
    out, _, results = small
    for cell in results["cells"]:
        run = read_run(cell["run"])
        assert run.path == out / cell["run_rel"]
        assert run.N == 20 and run.summary["task"] == "T3"
        assert run.summary["strategy"]["stages"] == cell["strategy"]["stages"]
        assert [s["iterations"] for s in run.summary["stages"]] == cell["iterations"]
        assert run.summary["success"] == cell["success"]
        assert run.summary["stages"][-1]["status"] == cell["status"]
        assert cell["check_passed"] is all(r.ok for r in check_run(run))
        assert "-m getup solve T3" in (out / cell["log"]).read_text()
        assert cell["report"] is None and not (run.path / "report.html").exists()


def test_repeats_give_identical_iteration_counts(small):
    _, _, results = small
    for cell in results["cells"]:
        assert len(cell["repeats"]) == 2
        assert cell["repeats"][0]["iterations"] == cell["repeats"][1]["iterations"]
        assert cell["deterministic"] is True
        assert cell["run"].endswith("-r2")


@pytest.fixture(scope="module")
def paper_cell(tmp_path_factory) -> tuple[Path, dict]:
    """One cell of the paper's problem (T4, A:F+C:2S at N = 100; about 1 s), no reports."""
    out = tmp_path_factory.mktemp("bench-paper")
    code, results = _bench(out, "--tasks", "T4", "--strategies", "A:F+C:2S", "--no-reports")
    assert code == 0
    return out, results


def test_paper_numbers_are_beside_ours(paper_cell):
    out, results = paper_cell
    (cell,) = results["cells"]
    assert cell["paper"] == {"status": "solved", "iterations": [175, 27], "seconds": [8, 37]}
    (row,) = _md_rows(out)
    assert row.startswith("| T4 | A:F+C:2S |")
    assert "175+27 = 202" in row and "8+37 = 45" in row
    its = "+".join(map(str, cell["iterations"])) + f" = {sum(cell['iterations'])}"
    assert its in row
    assert cell["success"] and "×" in row  # both solved: the ratios paper/ours are given
    text = (out / "table.md").read_text()
    assert "Where the time goes" in text and "The paper's columns are empty" not in text


def test_an_overridden_problem_gets_no_paper_numbers(small):
    out, _, results = small
    assert [c["paper"] for c in results["cells"]] == [None, None]
    rows = _md_rows(out)
    assert len(rows) == 2
    assert rows[0].startswith("| T3 | A:F+C:2S |") and rows[1].startswith("| T3 | A:F+C:1S |")
    assert "×" not in "".join(rows)  # no ratios against a different problem
    text = (out / "table.md").read_text()
    assert "The paper's columns are empty: --set N=20" in text
    assert "Two-stage vs one-stage" in text


def test_table_csv_has_the_same_cells(small):
    out, _, results = small
    with (out / "table.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert [(r["task"], r["strategy"]) for r in rows] == [("T3", k) for k in COLUMNS]
    for row, cell in zip(rows, results["cells"]):
        assert row["iterations"] == "+".join(map(str, cell["iterations"]))
        assert row["paper_iterations"] == ""  # N = 20 is not the paper's problem
        assert row["success"] == str(cell["success"])


def test_a_failing_cell_is_a_row_not_an_exception(tmp_path):
    plan = tmp_path / "tiny.toml"
    plan.write_text(TINY_PLAN)
    out = tmp_path / "bench"
    code, results = _bench(out, *SMALL, "--strategies", f"A:F+C:{plan}", "--no-reports")
    assert code == 0
    (cell,) = results["cells"]
    assert cell["success"] is False
    assert cell["status"] == "Maximum_Iterations_Exceeded"
    assert cell["iterations"] == [3]
    assert cell["strategy"]["stages"] == "tiny" and cell["paper"] is None
    (row,) = _md_rows(out)
    assert "**no** Maximum_Iterations_Exceeded" in row


def test_a_timed_out_cell_is_a_row_with_its_status(tmp_path):
    out = tmp_path / "bench"
    code, results = _bench(out, *SMALL, "--strategies", "A:F+C:1S", "--timeout", "0.2")
    assert code == 0
    (cell,) = results["cells"]
    assert cell["status"] == "timeout" and cell["success"] is False
    assert cell["iterations"] == [] and cell["total_wall_s"]["median"] is None
    assert "killed after the 0.2 s timeout" in (out / cell["log"]).read_text()
    assert "| T3 | A:F+C:1S | **no** timeout |" in _md_rows(out)[0]


def test_a_cell_report_is_written_and_linked(tmp_path):
    out = tmp_path / "bench"
    code, results = _bench(out, *SMALL, "--strategies", "A:F+C:1S")
    assert code == 0
    (cell,) = results["cells"]
    assert cell["report"] == "cells/T3-A-FC-1S/report.html"
    assert (out / cell["report"]).read_text().startswith("<!DOCTYPE html>")
    assert "[report](cells/T3-A-FC-1S/report.html)" in _md_rows(out)[0]


@pytest.mark.parametrize(("args", "field"), [
    (["--tasks", "T9"], "task"),
    (["--strategies", "A:F"], "--strategies"),
    (["--strategies", "X:F:1S"], "forces"),
    (["--strategies", "A:G:1S"], "contacts"),
    (["--strategies", "A:F:9S"], "stages"),
    (["--strategies", "A:F:1S,A:F:1S"], "twice"),
    (["--set", "nope=1"], "--set nope"),
    (["--repeat", "0"], "--repeat"),
    (["--jobs", "0"], "--jobs"),
    (["--model", "no/such/model.toml"], "--model: no/such/model.toml"),
    (["--scheduler", "localhost"], "--scheduler: 'localhost' is not"),
])
def test_bad_input_exits_2_before_any_solve(tmp_path, capsys, args, field):
    out = tmp_path / "bench"
    with pytest.raises(SystemExit) as exc:
        cli.main(["bench", "--out", str(out), *args])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and field in err
    assert not out.exists()


def test_a_folder_of_something_else_is_not_a_bench_folder(tmp_path, capsys):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("keep")
    with pytest.raises(SystemExit) as exc:
        cli.main(["bench", "--tasks", "T4", "--out", str(mine)])
    assert exc.value.code == 2 and "--out:" in capsys.readouterr().err
    assert sorted(p.name for p in mine.iterdir()) == ["thesis.tex"]


def test_default_columns_and_the_papers_table_ii():
    data = load_bench_data()
    assert data.columns[:4] == ("E:F:1S", "A:F:1S", "A:F+C:1S", "A:F+C:2S")
    assert len(data.paper) == 16
    assert data.paper[("T1", "E:F:1S")].record() == {"status": "failed", "iterations": None,
                                                    "seconds": None}
    assert data.paper[("T2", "E:F:1S")].status == "failed"
    t1 = data.paper[("T1", "A:F+C:2S")]
    assert t1.iterations == (272, 31) and t1.seconds == (11, 40)
    assert data.paper[("T4", "A:F:1S")].iterations == (340,)
    config = make_config(out="unused")
    assert [t.name for t in config.tasks] == ["T1", "T2", "T3", "T4"]
    assert [c.key for c in config.columns] == list(data.columns)


def test_parse_column_names_the_bad_field():
    column = parse_column("A:F+C:2S")
    assert (column.forces, column.contacts, column.plan, column.slug) == ("A", "F+C", "2S",
                                                                          "A-FC-2S")
    with pytest.raises(ConfigError, match="forces 'B'"):
        parse_column("B:F:1S")


def test_paper_exclusions_name_every_change_of_the_problem():
    from getup.bench.results import paper_exclusions

    assert paper_exclusions(["T1", "T4"], []) == []
    assert paper_exclusions(["T1", "mine/T1.toml"], ["N=20"]) == ["--set N=20",
                                                                "task mine/T1.toml"]
    assert paper_exclusions(["T1"], [], "/x/heavy.toml") == ["--model /x/heavy.toml"]


def test_a_bench_model_goes_to_every_cell_and_leaves_the_paper_out(tmp_path, monkeypatch):
    from getup.bench.cells import Cell, cell_item
    from getup.bench.results import paper_problem
    from getup.io.records import data_path
    from getup.sweep.child import solve_args

    (tmp_path / "body.toml").write_text(data_path("model.toml").read_text())
    monkeypatch.chdir(tmp_path)
    config = make_config("T1", "A:F+C:1S", out="unused", model="body.toml")
    assert config.model == str(tmp_path.resolve() / "body.toml")
    cell = Cell(config.tasks[0], config.columns[0], 1, Path("unused"))
    args = solve_args(cell_item(cell, config).record(), cell.folder)
    assert args[-2:] == ["--model", config.model]
    assert not paper_problem(config, config.tasks[0])
    assert paper_problem(make_config("T1", "A:F+C:1S", out="unused"), config.tasks[0])


def test_a_cell_folder_that_is_not_a_run_is_left_alone(tmp_path):
    plan = tmp_path / "tiny.toml"
    plan.write_text(TINY_PLAN)
    out = tmp_path / "bench"
    mine = out / "cells" / "T3-A-FC-tiny"  # repeat 1: no -r suffix
    mine.mkdir(parents=True)
    (mine / "notes.txt").write_text("keep")
    code, results = _bench(out, *SMALL, "--strategies", f"A:F+C:{plan}", "--no-reports",
                           "--force")
    assert code == 0
    (cell,) = results["cells"]
    assert cell["success"] is False and cell["status"] == "crashed (exit 2)"
    assert (mine / "notes.txt").read_text() == "keep"
    assert "is not a run folder" in (out / cell["log"]).read_text()
