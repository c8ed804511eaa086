"""``model.*`` and ``contact.*`` overrides: split from the task keys, validated, put in the laws."""

from __future__ import annotations

import pytest

from cli_helpers import run_cli
from getup.io.records import ConfigError
from getup.model.params import load_contact, load_model
from getup.solve.overrides import (
    all_keys,
    apply_contact,
    apply_model,
    plan_laws,
    split_overrides,
    stage_laws,
)
from getup.solve.plan import load_plan


def test_every_field_of_the_body_and_the_law_is_a_key():
    keys = all_keys()
    for k in ("N", "weights.qd", "model.m", "model.I", "model.h0", "contact.kappa",
              "contact.f0", "contact.xdot_hat", "contact.mu"):
        assert k in keys


def test_split_keeps_task_texts_and_parses_the_rest():
    split = split_overrides(["N=40", "model.m=[1, 2, 3, 4, 5]", "contact.mu=0.8"])
    assert split.task == ("N=40",)
    assert split.model == (("m", [1, 2, 3, 4, 5]),)
    assert split.contact == (("mu", 0.8),)
    assert split.physics and not split_overrides(["N=40"]).physics


@pytest.mark.parametrize(("texts", "key", "text"), [
    (["model.nope=1"], "model.nope", "unknown key"),
    (["contact.mu=1", "contact.mu=2"], "contact.mu", "given twice"),
])
def test_split_refuses_unknown_and_repeated_keys(texts, key, text):
    with pytest.raises(ConfigError) as exc:
        split_overrides(texts)
    assert exc.value.field == "overrides" and exc.value.key == key and text in str(exc.value)


def test_model_values_are_checked_like_the_file():
    model = load_model()
    heavy = apply_model(model, [("m", [m * 1.1 for m in model.m])])
    assert heavy.total_mass == pytest.approx(1.1 * model.total_mass)
    with pytest.raises(ConfigError, match=r"model\.m: expected 5 values") as exc:
        apply_model(model, [("m", [1.0, 2.0])])
    assert exc.value.direct
    with pytest.raises(ConfigError, match=r"model\.c\[0\].*exceeds"):
        apply_model(model, [("a", [0.1, 0.422, 0.532, 0.282, 0.355])])
    with pytest.raises(ConfigError, match=r"contact\.kappa: -1 is outside"):
        apply_contact(load_contact(), [("kappa", -1)])


def test_kappa_f0_xdot_hat_change_the_final_set_and_mu_every_stage():
    plan = load_plan("2S")  # pseudo-static on the relaxed law, then the nominal law
    relaxed, nominal = load_contact("relaxed"), load_contact("nominal")
    laws = stage_laws(plan, [("kappa", 7e4), ("f0", 150.0), ("xdot_hat", 0.05), ("mu", 0.7)])
    assert (laws[0].kappa, laws[0].f0, laws[0].xdot_hat, laws[0].mu) == (
        relaxed.kappa, relaxed.f0, relaxed.xdot_hat, 0.7)
    assert (laws[1].kappa, laws[1].f0, laws[1].xdot_hat, laws[1].mu) == (7e4, 150.0, 0.05, 0.7)
    assert stage_laws(plan) == [relaxed, nominal]


def test_a_portfolio_plan_has_its_first_members_laws_with_the_contact_overrides():
    portfolio = load_plan("P-FM")
    assert portfolio.portfolio
    assert plan_laws(portfolio) == stage_laws(load_plan(portfolio.portfolio[0]))
    assert plan_laws(load_plan("2S"), [("mu", 0.7)])[-1].mu == 0.7
    values = [("mu", 0.7), ("kappa", 7e4)]
    assert plan_laws(portfolio, values) == stage_laws(load_plan(portfolio.portfolio[0]), values)
    with pytest.raises(ConfigError, match="f0"):  # refused as for one plan
        plan_laws(portfolio, [("f0", 0.0)])


def test_bench_takes_a_portfolio_column(tmp_path):
    from getup.bench.cells import make_config

    config = make_config("T4", "A:F+C:2S,A:F+C:P-FM", out=str(tmp_path / "b"))
    assert [c.stages for c in config.columns] == ["2S", "P-FM"]


@pytest.mark.parametrize(("arg", "text"), [
    ("model.m=[1,2]", "--set model.m: expected 5 values, got 2\n"),
    ("contact.f0=0", "contact.f0: 0 is outside the allowed range"),
    ("model.nope=3", "--set model.nope: unknown key"),
])
def test_solve_names_the_bad_override_and_writes_nothing(tmp_path, capsys, arg, text):
    out = tmp_path / "run"
    code, _, err = run_cli(["solve", "T4", "--out", str(out), "--set", arg], capsys)
    assert code == 2 and text in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_solve_help_lists_the_new_keys(capsys):
    code, out, _ = run_cli(["solve", "--help"], capsys)
    assert code == 0
    assert "model.m" in out and "contact.xdot_hat" in out and "relaxed law" in out
