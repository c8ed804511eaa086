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
