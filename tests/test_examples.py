"""Every script in examples/ runs and ends with a solved, checked run folder."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from getup.io.runs import read_run

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_example_is_listed_here():
    assert sorted(p.stem for p in EXAMPLES.glob("*.py")) == ["another_body", "tuned_plan"]


@pytest.mark.parametrize("name", ["tuned_plan", "another_body"])
def test_example_solves_and_passes_the_check(tmp_path, capsys, name):
    out = tmp_path / name
    assert _load(name).main(out=str(out)) == 0
    assert "all checks pass" in capsys.readouterr().out
    assert read_run(out).summary["success"] is True
