"""The public API: every name of ``getup.__all__`` loads, and ``import getup`` stays cheap."""

from __future__ import annotations

import importlib
import subprocess
import sys

import getup


def test_every_public_name_loads_from_its_module():
    names = set(getup.__all__) - {"__version__"}
    assert names == set(getup._API)
    for name in sorted(names):
        module = importlib.import_module(getup._API[name])
        assert getattr(getup, name) is getattr(module, name), name
    assert set(getup.__all__) <= set(dir(getup))


def test_an_unknown_name_is_an_attribute_error():
    import pytest

    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        getup.no_such_name  # noqa: B018


def test_importing_getup_or_the_checker_loads_nothing_of_the_planner():
    code = ("import sys, getup, getup.check; "
            "print(sorted(m for m in ('casadi', 'getup.solve', 'getup.ocp', 'getup.model') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"


ROOMS = ("io", "model", "ocp", "solve", "sim", "sweep", "bench", "viz")
"""The subpackages whose ``__init__`` names its public names lazily (:mod:`getup._lazy`)."""


def test_every_rooms_public_name_loads_and_no_name_is_a_submodule():
    import pkgutil

    for room in ROOMS:
        package = importlib.import_module(f"getup.{room}")
        submodules = {m.name for m in pkgutil.iter_modules(package.__path__)}
        for module, names in package._API.items():
            for name in names:
                assert name not in submodules, f"getup.{room}.{name} is also a submodule"
                assert getattr(package, name) is getattr(importlib.import_module(module), name)
        assert set(package.__all__) <= set(dir(package)), room


def test_a_rooms_unknown_name_is_an_attribute_error_and_its_submodules_still_import():
    import pytest

    import getup.sim

    with pytest.raises(AttributeError, match=r"'getup\.sim' has no attribute 'no_such_name'"):
        getup.sim.no_such_name  # noqa: B018
    from getup.sim import falls  # a submodule, not a public name

    assert falls.__name__ == "getup.sim.falls"


def test_the_rooms_and_the_command_lines_parser_load_no_casadi_or_mujoco():
    code = ("import sys, getup.io, getup.model, getup.ocp, getup.solve, getup.sim, getup.sweep, "
            "getup.bench, getup.viz; from getup.cli import build_parser; build_parser(); "
            "print(sorted(m for m in ('casadi', 'mujoco', 'matplotlib', 'dask') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"
