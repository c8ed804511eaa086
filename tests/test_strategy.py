"""Stage plans are checked whole before any solve."""

from __future__ import annotations

import pytest

from getup.cli import main
from getup.config import ConfigError
from getup.strategy import load_plan

PLAN = """name = "bad"
description = "a middle stage names a contact set that does not exist"

[[stages]]
name = "one"
model = "static"
N = 30
contact = "relaxed"

[[stages]]
name = "two"
model = "dynamic"
contact = "stiff"
"""


def test_unknown_contact_set_of_any_stage_is_refused_by_name(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(PLAN)
    with pytest.raises(ConfigError, match=r"bad.toml: stages\[1\].contact: 'stiff' is not one of "
                                          r"nominal, relaxed"):
        load_plan(path)


def test_solve_with_such_a_plan_exits_2_before_solving(tmp_path, capsys):
    path = tmp_path / "bad.toml"
    path.write_text(PLAN)
    out = tmp_path / "run"
    with pytest.raises(SystemExit) as exit_:
        main(["solve", "T1", "--stages", str(path), "--out", str(out), "--quiet"])
    assert exit_.value.code == 2
    assert "stages[1].contact" in capsys.readouterr().err
    assert not out.exists()
