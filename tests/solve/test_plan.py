"""Stage plans are checked whole before any solve."""

from __future__ import annotations

import pytest

from getup.io.records import ConfigError
from getup.solve.ipopt import RESERVED_OPTIONS
from getup.solve.plan import load_plan
from plan_fixtures import IPOPT_PLAN, PLAN


def test_unknown_contact_set_of_any_stage_is_refused_by_name(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(PLAN)
    with pytest.raises(ConfigError, match=r"bad.toml: stages\[1\].contact: 'stiff' is not one of "
                                          r"nominal, relaxed"):
        load_plan(path)


@pytest.mark.parametrize("table, message", [
    ('mu_strategy = "fast"', r"stages\[0\].ipopt.mu_strategy: .*Allowed: monotone, adaptive"),
    ("mu_init = -1.0", r"stages\[0\].ipopt.mu_init: .*Allowed: 0 <"),
    ("no_such_option = 1", r"stages\[0\].ipopt.no_such_option: No such IPOPT option"),
    ("tol = 1e-3", r"stages\[0\].ipopt.tol: set by getup \(use the stage's tol\)"),
    ("mu_init = [1, 2]", r"stages\[0\].ipopt.mu_init: expected a string or a number"),
    ("max_soc = 1e20", r"stages\[0\].ipopt.max_soc: IPOPT would use 0, not 1e\+20"),
    ("acceptable_iter = 15.5", r"acceptable_iter: IPOPT would use 15, not 15.5"),
    ("acceptable_iter = 150.5", r"acceptable_iter: IPOPT would use 150, not 150.5"),  # 0.3 %
    ("mu_init = nan", r"mu_init: nan is not a finite number"),
    ('mu_init = "1e-3"', r"mu_init: type mismatch: IPOPT expects another type than a string"),
    ('output_file = "ipopt.out"', r"output_file: set by getup"),
])
def test_a_bad_ipopt_option_is_refused_by_name_before_any_solve(tmp_path, table, message):
    path = tmp_path / "bad.toml"
    path.write_text(IPOPT_PLAN.replace("mu_init = 0.01\nmax_soc = 2", table))
    with pytest.raises(ConfigError, match=message):
        load_plan(path)


def test_a_plan_needs_no_description(tmp_path):
    path = tmp_path / "plain.toml"
    path.write_text('name = "plain"\n\n[[stages]]\nname = "only"\nmodel = "dynamic"\n'
                    'contact = "nominal"\n')
    plan = load_plan(path)
    assert plan.description == "" and plan.on_failure == "continue"


@pytest.mark.parametrize("name", sorted(RESERVED_OPTIONS))
def test_every_option_getup_sets_itself_is_refused(tmp_path, name):
    path = tmp_path / "reserved.toml"
    path.write_text(IPOPT_PLAN.replace("mu_init = 0.01\nmax_soc = 2", f'{name} = "x"'))
    with pytest.raises(ConfigError, match=rf"ipopt\.{name}: set by getup"):
        load_plan(path)
