"""Re-planning from a neighbour: the multipliers file, the final stage warm-started, refusals;
the automatic contact set."""

import numpy as np
import pytest

import getup
from getup.io.records import ConfigError
from getup.io.task import load_task
from getup.model.params import load_model
from getup.solve import runner
from getup.solve.contacts import detect_contacts
from getup.solve.warm import FORMAT, load_neighbour


def test_a_run_keeps_its_final_multipliers(solve_small):
    code, run = solve_small("T1", N=30)
    assert code == 0
    with np.load(run / "multipliers.npz") as m:
        assert str(m["format"]) == FORMAT
        assert m["lam_g"].shape[0] == 30 and m["lam_q"].shape == (5, 30)
        assert [str(r) for r in m["rows"]].count("foot") == 4


def test_warm_start_solves_the_final_stage_only_and_says_so(solve_small):
    _, run = solve_small("T1", N=30)
    task = load_task("T1", ["N=30", "weights.qd=0.15"])
    nb = load_neighbour(run, task, load_model(), "A", (1, 4, 5))
    out = getup.solve_task(task, neighbour=nb)
    assert out.success
    s = out.summary
    assert len(s["stages"]) == 1 and s["stages"][0]["name"] == "dynamic"
    ws = s["strategy"]["warm_start"]
    assert ws["dual"] and ws["run"] == str(run) and ws["looser"] == []
    assert out.warm is not None  # the start point, as for a multi-stage run


def test_another_horizon_is_a_looser_start(solve_small):
    _, run = solve_small("T1", N=30)
    task = load_task("T1", ["N=40", "T=5.5"])
    nb = load_neighbour(run, task, load_model(), "A", (1, 4, 5))
    assert any(x.startswith("T 5.0 -> 5.5") for x in nb.looser)
    assert any(x.startswith("N 30 -> 40") for x in nb.looser)


@pytest.mark.parametrize("task, contacts, why", [("T3", "F+C", "start pose"),
                                                 ("T1", "F", "contact set")])
def test_what_cannot_be_carried_over_is_refused(solve_small, task, contacts, why):
    _, run = solve_small("T1", N=30)
    t = load_task(task)
    with pytest.raises(ConfigError, match=why) as err:
        load_neighbour(run, t, load_model(), "A", runner.active_contacts_of(t, contacts))
    assert err.value.field == "warm_start"


def test_auto_contacts_pick_the_supports_at_rest():
    picked, record, _ = detect_contacts(load_task("T1"), load_model(), runner._solve_stage)
    assert picked == (1, 4, 5)
    assert record["picked"] == [1, 4, 5] and len(record["end_fn"]) == 5
    assert min(record["end_fn"][i - 1] for i in picked) >= record["threshold"]


def test_auto_contacts_are_recorded_in_the_summary():
    out = getup.solve_task(load_task("T4", ["N=30"]), getup.load_strategy("A", "auto", "2S"))
    assert out.success
    s = out.summary
    assert s["strategy"]["contacts"] == "F+C"
    assert s["strategy"]["auto_contacts"]["picked"] == [2, 5] == s["active_contacts"]


def test_a_neighbour_loaded_for_another_problem_or_a_portfolio_is_refused(solve_small):
    """solve_task checks the neighbour against its own task, forces and set F, not only
    what load_neighbour was given; and refuses what a portfolio cannot honour."""
    _, run = solve_small("T1", N=30)
    model = load_model()
    task = load_task("T1", ["N=30"])
    nb = load_neighbour(run, load_task("T1", ["N=30", "T=4.5"]), model, "A", (1, 4, 5))
    with pytest.raises(ConfigError, match=r"loaded for T 4\.5, this solve has 5\.0") as exc:
        getup.solve_task(task, neighbour=nb)
    assert exc.value.field == "neighbour"
    nb = load_neighbour(run, task, model, "E", (1, 4, 5))
    with pytest.raises(ConfigError, match="loaded for forces E"):
        getup.solve_task(task, neighbour=nb)  # the default strategy is A
    nb = load_neighbour(run, task, model, "A", (5, 4, 1))  # the same set, in another order
    with pytest.raises(ConfigError, match="a portfolio") as exc:
        getup.solve_task(task, getup.load_strategy(stages="P-FM"), neighbour=nb)
    assert exc.value.field == "neighbour"
    law = getup.load_contact("nominal")
    with pytest.raises(ConfigError, match="not both"):
        getup.solve_task(task, contacts=[law] * 4, contact_overrides={"mu": 0.8})
    with pytest.raises(ConfigError, match="1 laws for the 2 stages of 2S"):
        getup.solve_task(task, getup.load_strategy(stages="2S"), contacts=[law])


def test_a_run_in_memory_and_non_finite_multipliers(solve_small):
    import dataclasses

    _, run = solve_small("T1", N=30)
    task = load_task("T1", ["N=30"])
    read = getup.read_run(run)
    assert load_neighbour(read, task, load_model(), "A", (1, 4, 5)).multipliers is not None
    nan = {**read.multipliers, "lam_g": read.multipliers["lam_g"] * np.nan}
    nb = load_neighbour(dataclasses.replace(read, multipliers=nan), task, load_model(), "A",
                        (1, 4, 5))
    assert nb.multipliers is None
    assert "multipliers.npz holds non-finite values: primal start only" in nb.looser
