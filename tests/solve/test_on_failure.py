"""A failed non-final stage is never passed through silently: the plan's ``on_failure`` rule
decides what follows, the summary says it, and a run continued from a failed iterate is not
a success."""

import pytest

import getup
from getup.solve.plan import Strategy, load_plan, plan_names

PLAN = """name = "fails-first"
on_failure = "{rule}"

[[stages]]
name = "coarse"
model = "static"
N = 10
contact = "relaxed"
max_iter = 2

[[stages]]
name = "final"
model = "dynamic"
contact = "nominal"
warm_start = "primal"
"""


def _run(tmp_path, rule):
    path = tmp_path / f"{rule}.toml"
    path.write_text(PLAN.format(rule=rule))
    task = getup.load_task("T1", ["N=20"])
    return getup.solve_task(task, Strategy("A", "F+C", load_plan(path))).summary


@pytest.mark.parametrize("rule", ["restart", "continue", "stop"])
def test_a_failed_first_stage_is_said_and_ruled(tmp_path, rule):
    summary = _run(tmp_path, rule)
    first = summary["stages"][0]
    assert not first["success"] and first["status"] == "Maximum_Iterations_Exceeded"
    (line,) = summary["strategy"]["fallback"]
    assert line.startswith("stage coarse failed (Maximum_Iterations_Exceeded): ")
    if rule == "stop":
        assert len(summary["stages"]) == 1 and not summary["success"]
        assert line.endswith("the run stopped")
    else:
        assert len(summary["stages"]) == 2
    if rule == "continue":
        assert not summary["success"]  # whatever the final stage did
        assert "not trusted" in line
    if rule == "restart":
        assert summary["success"] == summary["stages"][1]["success"]
        assert "initial guess" in line


def test_every_shipped_plan_restarts_after_a_failed_stage():
    for name in plan_names():
        plan = load_plan(name)
        assert plan.portfolio or plan.on_failure == "restart", name
