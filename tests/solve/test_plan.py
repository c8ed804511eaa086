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
    assert plan.description == "" and plan.on_failure == "restart"


@pytest.mark.parametrize("name", sorted(RESERVED_OPTIONS))
def test_every_option_getup_sets_itself_is_refused(tmp_path, name):
    path = tmp_path / "reserved.toml"
    path.write_text(IPOPT_PLAN.replace("mu_init = 0.01\nmax_soc = 2", f'{name} = "x"'))
    with pytest.raises(ConfigError, match=rf"ipopt\.{name}: set by getup"):
        load_plan(path)


def test_the_default_plan_adds_its_n100_stage_only_before_a_finer_final_grid():
    plan = load_plan("4S-FM")
    names = [s.name for s in plan.stages]
    assert names[-2] == "mid-dynamic" and plan.stages[-2].N == 100
    assert [s.name for s in plan.for_grid(100).stages] == names[:-2] + names[-1:]
    assert [s.name for s in plan.for_grid(60).stages] == names[:-2] + names[-1:]
    assert plan.for_grid(101).stages == plan.stages and plan.for_grid(200) is plan
    assert plan.kept_stages(150) == list(range(len(names)))


def _below_final_plan(tmp_path, stages):
    path = tmp_path / "mesh.toml"
    path.write_text('name = "mesh"\n' + "".join(
        f'\n[[stages]]\nname = "s{i}"\nmodel = "dynamic"\ncontact = "nominal"\n{body}\n'
        for i, body in enumerate(stages)))
    return path


def test_only_below_final_needs_a_stage_n_and_not_the_final_stage(tmp_path):
    with pytest.raises(ConfigError, match=r"stages\[0\].only_below_final: needs the stage's own N"):
        load_plan(_below_final_plan(tmp_path, ["only_below_final = true", ""]))
    with pytest.raises(ConfigError, match=r"stages\[1\].only_below_final: the final stage always"):
        load_plan(_below_final_plan(tmp_path, ["N = 30", "N = 60\nonly_below_final = true"]))


def test_a_final_stage_with_its_own_n_decides_what_is_below_it(tmp_path):
    plan = load_plan(_below_final_plan(tmp_path, ["N = 50\nonly_below_final = true", "N = 40"]))
    assert plan.kept_stages(200) == [1]  # the final grid is the stage's 40, not the task's 200


@pytest.mark.parametrize("members", [['"self.toml"'], ['"other.toml"']],
                         ids=["itself", "a portfolio naming it back"])
def test_a_portfolio_of_portfolios_is_refused_without_recursion(tmp_path, members):
    (tmp_path / "self.toml").write_text(f'name = "self"\ndescription = "x"\n'
                                        f'portfolio = [{", ".join(members)}]\n')
    (tmp_path / "other.toml").write_text('name = "other"\ndescription = "x"\n'
                                         'portfolio = ["self.toml"]\n')
    with pytest.raises(ConfigError, match=r"self.toml: portfolio\[0\]: .*is itself a portfolio"):
        load_plan(tmp_path / "self.toml")
