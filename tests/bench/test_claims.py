"""The paper's claims in table.md, on synthetic results (no solves): each verdict can flip."""

from __future__ import annotations

import copy

import pytest

from getup.bench.claims import claim_rows, claims_markdown
from getup.bench.paper import load_bench_data
from getup.bench.results import two_stage_reductions

DATA = load_bench_data()
TASKS = ("T1", "T2", "T3", "T4")
COLUMNS = ("E:F:1S", "A:F:1S", "A:F+C:1S", "A:F+C:2S", "A:F+C:4S-FM")
# Whole-run seconds and iterations of a bench that confirms every claim: F+C faster than F
# except on T3 (as in the paper), 2S 90 % faster than 1S with 80 % fewer dynamic iterations,
# our default 4S-FM at 0.2 x the time of 1S with 50 fine-grid iterations.
WALL = {"E:F:1S": 4.0, "A:F:1S": 5.0, "A:F+C:1S": 4.0, "A:F+C:2S": 0.4, "A:F+C:4S-FM": 0.8}
ITS = {"E:F:1S": [300], "A:F:1S": [300], "A:F+C:1S": [200], "A:F+C:2S": [60, 40],
       "A:F+C:4S-FM": [30, 30, 30, 50]}


def _cell(task: str, column: str) -> dict:
    wall, its = WALL[column], list(ITS[column])
    if task == "T3" and column == "A:F+C:1S":  # the paper's exception: F+C slower on T3
        wall, its = 6.0, [400]
    paper = DATA.paper[task, column].record() if (task, column) in DATA.paper else None
    return {"task": task, "column": column, "success": True, "check_passed": True,
            "status": "Solve_Succeeded", "iterations": its,
            "total_wall_s": {"median": wall, "min": wall, "max": wall},
            "objective": [12.0, 10.0] if len(its) > 1 else [10.0], "paper": paper}


def _results() -> dict:
    cells = [_cell(t, c) for t in TASKS for c in COLUMNS]
    return {"cells": cells, "provenance": {"overrides": []},
            "two_stage_reductions": two_stage_reductions(cells)}


def _verdicts(results: dict) -> list[str]:
    return [r.verdict for r in claim_rows(results)]


def _cell_of(results: dict, task: str, column: str) -> dict:
    return next(c for c in results["cells"] if (c["task"], c["column"]) == (task, column))


def _refresh(results: dict) -> dict:
    results["two_stage_reductions"] = two_stage_reductions(results["cells"])
    return results


def test_every_claim_is_met_when_every_number_agrees():
    assert DATA.claims.ours == "A:F+C:4S-FM"
    assert _verdicts(_results()) == ["met"] * 8
    text = claims_markdown(_results())
    assert text.startswith("### The paper's claims, checked on this machine")
    assert "T3 400 / 300 it, 6.00 / 5.00 s (the paper's exception)" in text
    assert "the paper's failed cells: T1 E:F:1S solves here, T2 E:F:1S solves here" in text


@pytest.mark.parametrize("failing, task, column, change", [
    ({0}, "T2", "A:F:1S", {"check_passed": False}),                # a paper cell fails check
    ({0, 1}, "T4", "A:F:1S", {"success": False}),                  # scheme A fails a task
    ({2}, "T3", "E:F:1S", {"objective": [10.5]}),                  # E and A end apart
    ({3}, "T1", "A:F+C:1S", {"iterations": [301]}),                # F+C slower than F on T1
    ({4}, "T2", "A:F+C:2S", {"total_wall_s": {"median": 1.0}}),    # 2S only 75 % faster
    ({5}, "T4", "A:F+C:2S", {"iterations": [60, 60]}),             # dynamic iterations -70 %
    ({6}, "T1", "A:F+C:2S", {"objective": [12.0, 10.2]}),          # 2S 2 % above 1S
    ({7}, "T2", "A:F+C:4S-FM", {"total_wall_s": {"median": 1.2}}),  # ours 0.3 x 1S
    ({7}, "T3", "A:F+C:4S-FM", {"objective": [12.0, 10.2]}),       # ours 2 % above the best
    ({7}, "T4", "A:F+C:4S-FM", {"iterations": [30, 30, 30, 101]}),  # 101 fine iterations
    ({7}, "T1", "A:F+C:4S-FM", {"check_passed": False}),           # ours fails the check
])
def test_each_claim_can_fail(failing, task, column, change):
    results = copy.deepcopy(_results())
    _cell_of(results, task, column).update(change)
    verdicts = _verdicts(_refresh(results))
    assert {i for i, v in enumerate(verdicts) if v == "not met"} == failing, verdicts
    assert "**not met**" in claims_markdown(results)


def test_a_crashed_cell_is_a_failed_claim_not_a_crash():
    crashed = {"success": False, "check_passed": None, "status": "timeout", "iterations": [],
               "objective": [], "total_wall_s": {"median": None, "min": None, "max": None}}
    results = copy.deepcopy(_results())
    _cell_of(results, "T1", "A:F+C:2S").update(crashed)
    verdicts = _verdicts(_refresh(results))
    assert [verdicts[i] for i in (0, 4, 5)] == ["not met"] * 3
    assert "T1 — (90 %)" in claims_markdown(results)


def test_missing_cells_are_not_judged():
    results = _results()
    results["cells"] = [c for c in results["cells"] if c["task"] != "T4"]
    verdicts = _verdicts(_refresh(results))
    assert [verdicts[i] for i in (0, 1, 4, 5)] == ["not judged"] * 4
    only = _results()
    only["cells"] = [c for c in only["cells"] if c["column"] == "A:F+C:2S"]
    assert _verdicts(_refresh(only))[2] == "not judged"  # no task with both E and A


def test_a_bench_of_another_problem_has_no_claims_section():
    assert claim_rows({**_results(), "provenance": {"overrides": ["N=20"]}}) == []
    assert claims_markdown({**_results(), "provenance": {"model": "mine.toml"}}) == ""
    results = _results()
    for c in results["cells"]:
        c["paper"] = None  # e.g. a task file of the user's
    assert claim_rows(results) == []


def test_the_claims_are_data_and_a_bad_value_is_named(tmp_path):
    from getup.io.records import ConfigError, data_path

    text = data_path("bench.toml").read_text()
    assert DATA.claims.two_stage == "A:F+C:2S" and DATA.claims.time_reduction == 0.78
    bad = tmp_path / "bench.toml"
    bad.write_text(text.replace("time_reduction = 0.78", "time_reduction = 1.5"))
    with pytest.raises(ConfigError, match=r"bench.toml: claims.time_reduction"):
        load_bench_data(bad)
    bad.write_text(text.replace('two_stage = "A:F+C:2S"', 'two_stage = "A:F+C:2s"'))
    with pytest.raises(ConfigError, match=r"claims.two_stage: 'A:F\+C:2s' is not a column"):
        load_bench_data(bad)
    bad.write_text(text.replace("[claims]", "[not_claims]"))
    with pytest.raises(ConfigError, match=r"claims: missing table"):
        load_bench_data(bad)
    bad.write_text(text.replace('columns = ["E:F:1S"', 'columns = [1, "E:F:1S"'))
    with pytest.raises(ConfigError, match=r"bench.toml: columns\[0\]: expected a string"):
        load_bench_data(bad)


@pytest.mark.parametrize("wall, verdict", [(3.0, "met"), (4.4, "not met")])
def test_where_one_stage_ends_in_a_worse_optimum_the_default_is_judged_at_quality(wall,
                                                                                   verdict):
    """1S 5 % above the default's objective: the default must end lower in at most 1S's
    time (0.75 x passes, 1.1 x fails), not within 0.25 x."""
    results = copy.deepcopy(_results())
    _cell_of(results, "T2", "A:F+C:1S").update(objective=[10.5])
    _cell_of(results, "T2", "A:F+C:4S-FM")["total_wall_s"] = {"median": wall, "min": wall,
                                                              "max": wall}
    rows = claim_rows(_refresh(results))
    assert rows[7].verdict == verdict
    assert f"T2 {wall / 4.0:.2f} x (at quality: A:F+C:1S ends +5.0 %)" in rows[7].measured
