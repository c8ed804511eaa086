"""The bench's target section, on synthetic results (no solves): each verdict can flip."""

from __future__ import annotations

import copy

import pytest

from getup.bench.claims import target_rows, targets_markdown
from getup.bench.results import two_stage_reductions

PAPER_COLUMNS = ("E:F:1S", "A:F:1S", "A:F+C:1S", "A:F+C:2S")
TASKS = ("T1", "T2", "T3", "T4")


def _cell(task: str, column: str, *, its=(50, 20), wall=1.0, objective=10.0, paper=True,
          success=True, check=True) -> dict:
    return {"task": task, "column": column, "success": success, "check_passed": check,
            "status": "Solve_Succeeded" if success else "Infeasible_Problem_Detected",
            "iterations": list(its), "total_wall_s": {"median": wall, "min": wall, "max": wall},
            "objective": [objective], "deterministic": True,
            "paper": ({"status": "solved", "iterations": [100, 30], "seconds": [10.0, 40.0]}
                      if paper else None)}


def _results(**changes) -> dict:
    """16 paper cells that meet every target, plus one column of ours that does too."""
    cells = []
    for t in TASKS:
        for col in PAPER_COLUMNS:
            wall = 10.0 if col == "A:F+C:1S" else 1.0
            cells.append(_cell(t, col, wall=wall))
        cells.append(_cell(t, "A:F+C:3S-E", wall=0.5, objective=9.0, paper=False))
    reductions = [{"task": t, "one_stage_s": 10.0, "two_stage_s": 1.0, "reduction": 0.9,
                   "paper_reduction": 0.8, "both_solved": True} for t in TASKS]
    results = {"cells": cells, "wall_s": 100.0, "jobs": 2, "repeat": 2,
               "provenance": {"overrides": []}, "two_stage_reductions": reductions}
    results.update(changes)
    return results


def _verdicts(results: dict) -> list[str]:
    return [r.verdict for r in target_rows(results)]


def test_all_targets_met_when_every_number_is_inside():
    assert _verdicts(_results()) == ["met"] * 7
    assert "| met |" in targets_markdown(_results())


@pytest.mark.parametrize("index, change", [
    (0, lambda r: r["cells"][0].update(check_passed=False)),       # a paper cell fails check
    (1, lambda r: r["cells"][3].update(total_wall_s={"median": 3.5})),   # 2S over 3 s
    (2, lambda r: r["cells"][3].update(iterations=[50, 31])),       # more than the paper's 30
    (3, lambda r: r["two_stage_reductions"][1].update(reduction=0.7)),   # below the paper's
    (6, lambda r: r["cells"][4].update(total_wall_s={"median": 2.0})),   # ours slower on T1
    (6, lambda r: r["cells"][9].update(objective=[10.2])),          # ours 2 % above 2S
    (5, lambda r: r["cells"][7].update(deterministic=False)),       # repeats disagree
    (6, lambda r: r["cells"][4].update(check_passed=False)),        # ours fails the check
    (3, lambda r: r["two_stage_reductions"][2].update(both_solved=False)),  # a cell failed
])
def test_each_target_can_fail(index, change):
    results = copy.deepcopy(_results())
    change(results)
    verdicts = _verdicts(results)
    assert verdicts[index] == "not met"
    assert verdicts.count("not met") == 1
    assert "**not met**" in targets_markdown(results)


def test_a_crashed_or_timed_out_cell_is_a_failed_target_not_a_crash():
    crashed = {"success": False, "check_passed": None, "status": "timeout", "iterations": [],
               "objective": [], "total_wall_s": {"median": None, "min": None, "max": None}}
    results = copy.deepcopy(_results())
    results["cells"][3].update(crashed)  # T1's 2S cell: no stage ran
    verdicts = _verdicts(results)
    assert [verdicts[i] for i in (0, 1, 2, 6)] == ["not met"] * 4
    text = targets_markdown(results)
    assert "T1 — (30)" in text and "T1: no A:F+C:2S solution to compare with" in text
    results["two_stage_reductions"] = two_stage_reductions(results["cells"])
    assert _verdicts(results)[3] == "not met"  # no 2S time on T1: the reduction is short
    assert "T1 — (" in targets_markdown(results)
    results = copy.deepcopy(_results())
    results["cells"][4].update(crashed)  # our column's T1 cell
    assert _verdicts(results)[6] == "not met"
    assert "T1 timeout" in targets_markdown(results)


def test_our_column_without_any_2s_cell_is_not_judged():
    results = copy.deepcopy(_results())
    results["cells"] = [c for c in results["cells"] if c["column"] != "A:F+C:2S"]
    assert _verdicts(results)[-1] == "not judged"


def test_the_table_wall_is_judged_only_on_a_comparable_bench():
    over = _results(wall_s=200.0)  # more solves than the 16 cells once: not comparable
    assert _verdicts(over)[4] == "not judged"
    exact = _results(wall_s=200.0, repeat=1)
    exact["cells"] = [c for c in exact["cells"] if c["paper"] is not None]
    assert _verdicts(exact)[4] == "not met"
    assert _verdicts(_results(jobs=4))[4] == "not judged"


def test_one_repeat_or_missing_cells_are_not_judged():
    assert _verdicts(_results(repeat=1))[5] == "not judged"
    partial = _results()
    partial["cells"] = [c for c in partial["cells"] if c["task"] != "T4"]
    partial["two_stage_reductions"] = partial["two_stage_reductions"][:3]
    assert _verdicts(partial)[:4] == ["not judged"] * 4


def test_a_bench_of_another_problem_has_no_target_section():
    assert target_rows(_results(provenance={"overrides": ["N=20"]})) == []
    assert targets_markdown(_results(provenance={"overrides": ["N=20"]})) == ""


def test_a_bench_without_the_papers_cells_has_no_target_section():
    results = _results()
    for c in results["cells"]:
        c["paper"] = None  # e.g. a task file of the user's
    assert target_rows(results) == []


def test_the_targets_are_data_and_a_bad_value_is_named(tmp_path):
    from getup.bench.paper import load_bench_data
    from getup.io.records import ConfigError, data_path

    text = data_path("bench.toml").read_text()
    assert load_bench_data().targets.two_stage == "A:F+C:2S"
    bad = tmp_path / "bench.toml"
    bad.write_text(text.replace("two_stage_wall_s = 3.0", "two_stage_wall_s = -3.0"))
    with pytest.raises(ConfigError, match=r"bench.toml: targets.two_stage_wall_s"):
        load_bench_data(bad)
    bad.write_text(text.replace('two_stage = "A:F+C:2S"', 'two_stage = "A:F+C:2s"'))
    with pytest.raises(ConfigError, match=r"targets.two_stage: 'A:F\+C:2s' is not a column"):
        load_bench_data(bad)
    bad.write_text(text.replace("[targets]", "[not_targets]"))
    with pytest.raises(ConfigError, match=r"targets: missing table"):
        load_bench_data(bad)


def test_a_failed_cell_fails_its_targets_even_when_its_numbers_look_fine():
    results = copy.deepcopy(_results())
    results["cells"][1].update(success=False)  # A:F:1S on T1: checked, fast, but failed
    assert _verdicts(results)[0] == "not met"
    results = copy.deepcopy(_results())
    results["cells"][3].update(success=False)  # 2S on T1, 1 s: not a solved run
    verdicts = _verdicts(results)
    assert verdicts[0] == "not met" and verdicts[1] == "not met"


def test_as_many_iterations_as_the_paper_is_met():
    results = copy.deepcopy(_results())
    results["cells"][3].update(iterations=[50, 30])  # the paper's 30 exactly
    assert _verdicts(results)[2] == "met"
