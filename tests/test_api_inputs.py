"""The Python API refuses what the command line refuses, with the library's own errors.

A bad argument is a ConfigError naming it (a ValueError), a bad run folder a RunFormatError,
never an AttributeError, TypeError or IsADirectoryError, and before any work is done.
"""

from __future__ import annotations

import pytest

import getup
from viz_fixtures import make_run


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return make_run(tmp_path_factory.mktemp("api") / "run")


@pytest.mark.parametrize(("args", "words"), [
    (("T4", "N=60"), "overrides: expected a list of KEY=VALUE strings, got 'N=60'"),
    (("T4", [60]), "overrides: 60: expected a KEY=VALUE string"),
    ((4,), "task: expected a task name or a path, got 4"),
    (("T1", ["active_contacts=[]"]), "active_contacts: empty"),
    (("T1", ["N=1e9"]), "N: expected an integer in [4, 2000], got 1000000000.0"),
])
def test_load_task_refuses_what_the_command_line_refuses(args, words):
    with pytest.raises(getup.ConfigError) as caught:
        getup.load_task(*args)
    assert words in str(caught.value)


@pytest.mark.parametrize(("kwargs", "field"), [
    ({"dt": 1.0}, "dt"), ({"dt": 0.0}, "dt"), ({"dt": float("nan")}, "dt"), ({"dt": "0.01"}, "dt"),
    ({"method": "rk4"}, "method"), ({"controller": "pid"}, "controller"),
    ({"controller": "open", "weights": None}, "options"), ({"contact": "soft"}, "contact"),
    ({"label": "../x"}, "label"),
])
def test_simulate_refuses_before_any_work(run_dir, kwargs, field):
    with pytest.raises(getup.ConfigError) as caught:
        getup.simulate(run_dir, **kwargs)
    assert caught.value.field == field
    assert not (run_dir / "sim").exists()


@pytest.mark.parametrize(("kwargs", "field"), [
    ({"jobs": 0}, "jobs"), ({"jobs": 1.5}, "jobs"), ({"n": 0}, "samples"), ({"n": True}, "samples"),
    ({"seed": -1}, "seed"), ({"kick": float("inf")}, "kick"), ({"kick": -0.1}, "kick"),
    ({"kick": 1e300}, "kick"),
    ({"dt": 1.0}, "dt"), ({"controller": "pid"}, "controller"), ({"contact": "soft"}, "contact"),
])
def test_run_montecarlo_refuses_before_any_work(run_dir, kwargs, field):
    with pytest.raises(getup.ConfigError) as caught:
        getup.run_montecarlo(run_dir, **kwargs)
    assert caught.value.field == field
    assert not (run_dir / "sim").exists()


def test_check_run_and_simulate_take_the_same_kinds_of_run(run_dir, tmp_path):
    run = getup.read_run(run_dir)
    for given in (run_dir, str(run_dir), run):
        assert getup.check_run(given)
    for reader in (getup.check_run, getup.simulate, getup.run_montecarlo, getup.read_run):
        for wrong in (42, None, tmp_path / "nowhere"):
            with pytest.raises(getup.RunFormatError):
                reader(wrong)
    # A run without the bounds a simulation needs: said of the folder, not a KeyError.
    with pytest.raises(getup.RunFormatError, match="which a simulation needs"):
        getup.simulate(run)
    assert not (run_dir / "sim").exists()


def _model():
    return getup.load_model()


@pytest.mark.parametrize(("call", "field"), [
    (lambda: getup.solve_task("T1"), "task"),
    (lambda: getup.solve_task(getup.load_task("T1"), "A:F+C:2S"), "strategy"),
    (lambda: getup.solve_task(getup.load_task("T1"), model="model.toml"), "model"),
    (lambda: getup.solve_task(getup.load_task("T1"), margins="robust"), "margins"),
    (lambda: getup.solve_task(getup.load_task("T1"), neighbour="runs/T1"), "neighbour"),
    (lambda: getup.solve_task(getup.load_task("T1"), contacts="nominal"), "contacts"),
    (lambda: getup.solve_task(getup.load_task("T1"), contact_overrides="contact.mu=0.8"),
     "contact_overrides"),
    (lambda: getup.load_strategy("A", "F+C", 3), "stages"),
    (lambda: getup.load_model(3), "model"),
    (lambda: getup.load_margins(3, "T1"), "margins"),
    (lambda: getup.apply_model(_model(), ["m=3"]), "values"),
    (lambda: getup.apply_model(_model(), "model.m=3"), "values"),
    (lambda: getup.apply_model(3, []), "model"),
    (lambda: getup.apply_contact(getup.load_contact(), [("mu", float("nan"))]), None),
    (lambda: getup.task_poses(_model(), getup.load_contact(), "T1"), "task"),
    (lambda: getup.load_neighbour("runs/T1", "T1", _model(), "A", (1, 4, 5)), "task"),
    (lambda: getup.load_neighbour("runs/T1", getup.load_task("T1"), _model(), "A", 3),
     "active_contacts"),
    (lambda: getup.simulate("runs/T1", setting="fast"), "setting"),
])
def test_an_argument_of_another_kind_is_a_config_error_naming_it(call, field):
    with pytest.raises(getup.ConfigError) as caught:
        call()
    assert caught.value.field == field, str(caught.value)


def test_a_body_or_law_changes_as_pairs_or_a_mapping():
    model = getup.apply_model(_model(), {"model.h0": 0.09})
    assert model.h0 == 0.09 and getup.apply_model(_model(), [("h0", 0.09)]) == model


@pytest.mark.parametrize(("args", "words"), [
    ((3, {}), "summary: expected a dict"), (({}, 3), "traj: expected a dict"),
])
def test_write_run_refuses_what_is_not_a_run(tmp_path, args, words):
    with pytest.raises(getup.RunFormatError, match=words):
        getup.write_run(tmp_path / "new", *args)
    assert not (tmp_path / "new").exists()


@pytest.mark.parametrize(("kwargs", "field"), [
    ({"engine": "bullet"}, "engine"),
    ({"geometry": "capsules"}, "geometry"),
    ({"noise": True}, "noise"),
    ({"delay": 1}, "delay"),
    ({"estimator": "predict"}, "estimator"),
    ({"engine": "mujoco", "contact": "sharp"}, "contact"),
    ({"label": "../x"}, "label"),
])
def test_setup_simulation_refuses_what_the_command_line_refuses(run_dir, kwargs, field):
    """What ``getup simulate`` refuses among its options is refused by the library call it
    makes, naming the argument, before the run is read or anything written."""
    with pytest.raises(getup.ConfigError) as caught:
        getup.setup_simulation(run_dir / "nowhere", "open", **kwargs)
    assert caught.value.field == field
