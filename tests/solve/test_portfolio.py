"""Portfolios: the race (``rule = "first"``, P-FM) keeps the first success and stops the
other; the fallback (``rule = "fallback"``) runs its plans in turn, each only if the ones
before it failed; every attempt is recorded in the summary."""

import pytest

from getup.solve.plan import Strategy, load_plan
from getup.solve.portfolio import run_in_turn
from getup.solve.runner import RunOutcome

FALLBACK = """name = "try"
portfolio = ["2S", "3S-E"]
rule = "fallback"
"""


@pytest.fixture
def strategy(tmp_path):
    path = tmp_path / "try.toml"
    path.write_text(FALLBACK)
    return Strategy("A", "F+C", load_plan(path))


def _fake(succeeds: dict[str, bool], calls: list[str]):
    """A member solve that succeeds or fails by plan name, 10 iterations a stage."""

    def solve(task, member, model, on_stage=None):
        name = member.plan.name
        calls.append(name)
        status = "Solve_Succeeded" if succeeds[name] else "Infeasible_Problem_Detected"
        stages = [{"name": s.name, "status": status if i == len(member.plan.stages) - 1
                   else "Solve_Succeeded", "objective": 1.0, "iterations": 10}
                  for i, s in enumerate(member.plan.stages)]
        for i, stage in enumerate(stages):
            if on_stage is not None:
                on_stage(i, stage)
        summary = {"success": succeeds[name], "stages": stages, "wall_s": 0.0,
                   "iterations": 10 * len(stages),
                   "strategy": {"forces": "A", "contacts": "F+C", "stages": name}}
        return RunOutcome(summary=summary, traj={}, warm=None)

    return solve


def test_the_next_plan_runs_only_after_a_failure_and_both_are_recorded(strategy):
    calls, seen = [], []
    out = run_in_turn(None, strategy, None, _fake({"2S": False, "3S-E": True}, calls),
                      on_stage=lambda i, s: seen.append(s["name"]))
    assert calls == ["2S", "3S-E"]
    s = out.summary
    assert s["success"] and s["strategy"]["stages"] == "try"
    portfolio = s["strategy"]["portfolio"]
    assert portfolio["rule"] == "fallback" and portfolio["winner"] == "3S-E"
    assert [(r["plan"], r["status"]) for r in portfolio["results"]] == [
        ("2S", "Infeasible_Problem_Detected"), ("3S-E", "Solve_Succeeded")]
    assert s["iterations"] == 20 + 30  # every plan that ran, not only the winner's
    assert [st["name"] for st in s["stages"]] == ["pseudo-static", "coarse-dynamic", "dynamic"]
    assert seen == ["2S/pseudo-static", "2S/dynamic", "3S-E/pseudo-static",
                    "3S-E/coarse-dynamic", "3S-E/dynamic"]


def test_a_success_ends_the_turn(strategy):
    calls = []
    out = run_in_turn(None, strategy, None, _fake({"2S": True, "3S-E": True}, calls))
    assert calls == ["2S"]
    results = out.summary["strategy"]["portfolio"]["results"]
    assert [r["status"] for r in results] == ["Solve_Succeeded", "not run"]
    assert out.summary["iterations"] == 20


def test_when_every_plan_fails_the_first_plans_run_is_returned_unsuccessful(strategy):
    out = run_in_turn(None, strategy, None, _fake({"2S": False, "3S-E": False}, []))
    assert not out.success
    assert out.summary["strategy"]["portfolio"]["winner"] == "2S"
    assert len(out.summary["stages"]) == 2
    assert out.summary["iterations"] == 50


QUICK_FAIL = """name = "quick-fail"
[[stages]]
name = "dynamic"
model = "dynamic"
contact = "nominal"
max_iter = 2
"""

REAL = """name = "real"
portfolio = ["quick-fail.toml", "2S"]
rule = "fallback"
"""


def test_a_real_fallback_solves_with_the_contact_overrides_after_a_failed_plan(tmp_path):
    import getup

    (tmp_path / "quick-fail.toml").write_text(QUICK_FAIL)
    (tmp_path / "real.toml").write_text(REAL)
    strategy = getup.load_strategy("A", "F+C", str(tmp_path / "real.toml"))
    out = getup.solve_task(getup.load_task("T4", ["N=30"]), strategy,
                           contact_overrides=[("mu", 0.9)])
    s = out.summary
    assert s["success"], s["strategy"]
    results = s["strategy"]["portfolio"]["results"]
    assert [r["plan"] for r in results] == ["quick-fail", "2S"]
    assert results[0]["status"] == "Maximum_Iterations_Exceeded" and results[1]["success"]
    assert s["contact"]["mu"] == 0.9  # the overrides reached the member that ran
    assert s["iterations"] == 2 + sum(st["iterations"] for st in s["stages"])


def test_a_real_race_keeps_the_first_success_and_stops_the_other():
    import getup

    strategy = getup.load_strategy("A", "F+C", "P-FM")  # 4S-FM and 2S, one process each
    out = getup.solve_task(getup.load_task("T4", ["N=30"]), strategy)
    s = out.summary
    assert s["success"], s["strategy"]
    portfolio = s["strategy"]["portfolio"]
    assert portfolio["plans"] == ["4S-FM", "2S"] and portfolio["rule"] == "first"
    by = {r["plan"]: r for r in portfolio["results"]}
    winner = portfolio["winner"]
    assert by[winner]["success"] and by[winner]["iterations"] == s["iterations"]
    other = by["2S" if winner == "4S-FM" else "4S-FM"]
    assert other["status"] == "stopped" or other["success"]  # stopped, or done in the meantime
    assert [st["name"] for st in s["stages"]] == [
        st.name for st in load_plan(winner).for_grid(30).stages]  # N = 30: no N = 100 stage
