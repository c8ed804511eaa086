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
