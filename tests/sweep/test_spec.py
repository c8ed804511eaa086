"""Sweep specs and their items: parsing, errors naming the spec field, expansion, keys."""

from __future__ import annotations

from pathlib import Path

import pytest

from cli_helpers import run_cli
from getup.io.records import ConfigError
from getup.solve.plan import load_plan
from getup.sweep.items import expand, make_item
from getup.sweep.spec import load_spec, sweep_names

SMALL = """name = "small"
[base]
task = "T4"
strategy = "A:F+C:2S"
set = { N = 40 }
[grid]
"weights.qd" = [0.05, 0.1]
"contact.mu" = [0.8, 1.0]
[monte_carlo]
samples = 2
seed = 0
"model.m" = { rel = 0.10 }
"""


def _spec(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "spec.toml"
    path.write_text(text)
    return path


def test_the_spec_format_example_expands_to_grid_times_samples(tmp_path):
    spec = load_spec(_spec(tmp_path, SMALL))
    items = expand(spec)
    assert len(items) == 2 * 2 * 2
    assert len({i.key for i in items}) == 8
    first = items[0]
    assert first.task == "T4" and first.strategy == "A:F+C:2S" and first.poses
    assert dict(first.params)["weights.qd"] == 0.05 and dict(first.params)["contact.mu"] == 0.8
    masses = dict(first.params)["model.m"]
    assert len(masses) == 5
    base = [6.32, 20.7, 36.8, 3.96, 3.26]
    assert all(0.9 * b <= m <= 1.1 * b for m, b in zip(masses, base))
    assert len(set(round(m / b, 6) for m, b in zip(masses, base))) == 5  # one factor an entry
    # the same draws at every grid point, different ones for the other sample
    same = [dict(i.params)["model.m"] for i in items if dict(i.params)["sample"] == 0]
    assert all(m == masses for m in same)
    assert dict(items[1].params)["model.m"] != masses


def test_keys_are_stable_and_follow_the_spec(tmp_path):
    a = [i.key for i in expand(load_spec(_spec(tmp_path, SMALL)))]
    assert a == [i.key for i in expand(load_spec(_spec(tmp_path, SMALL)))]
    b = [i.key for i in expand(load_spec(_spec(tmp_path, SMALL.replace("seed = 0",
                                                                        "seed = 1"))))]
    assert not set(a) & set(b)
    assert make_item("T4", "A:F+C:2S", ["N=40"]).key != make_item("T4", "A:F+C:2S",
                                                                   ["N=41"]).key


def test_a_task_files_comments_do_not_change_the_key_its_values_do(tmp_path):
    from getup.io.records import data_path

    text = data_path("tasks", "T4.toml").read_text().replace('name = "T4"', 'name = "mine"')
    task = tmp_path / "mine.toml"
    task.write_text(text)
    key = make_item(str(task), "A:F+C:2S", []).key
    task.write_text("# a comment of mine\n" + text)
    assert make_item(str(task), "A:F+C:2S", []).key == key
    task.write_text(text.replace("T = 5.0", "T = 5.5"))
    assert make_item(str(task), "A:F+C:2S", []).key != key


def test_scales_and_absolute_distributions(tmp_path):
    text = """name = "s"
[base]
task = "T2"
[grid]
"weights.u" = { scale = [0.3, 3] }
[monte_carlo]
samples = 3
N = { choice = [30, 50] }
T = { uniform = [3.0, 8.0] }
"contact.kappa" = { loguniform = [5e4, 2e5] }
"""
    items = expand(load_spec(_spec(tmp_path, text)))
    assert len(items) == 6
    for item in items:
        p = dict(item.params)
        assert p["weights.u"] in ("x0.3", "x3") and p["N"] in (30, 50)
        assert 3.0 <= p["T"] <= 8.0 and 5e4 <= p["contact.kappa"] <= 2e5
        u = next(s for s in item.set if s.startswith("weights.u="))
        assert ("3e-05" in u) == (p["weights.u"] == "x0.3")


def test_shipped_specs_are_named_like_tasks():
    assert {"robustness", "robustness-full", "grid"} <= set(sweep_names())
    grid = expand(load_spec("grid"), check=False)
    assert len(grid) == 4 * 4 * 9
    rob = load_spec("robustness")
    # checked as getup solve would: the contact.* draws are taken by the portfolio's plans
    assert len(expand(rob)) == 100 and rob.strategy == "A:F+C:4S-R"
    plan = load_plan("4S-R")  # the default 4S-FM first, the restarts after it
    assert plan.rule == "fallback" and [load_plan(p).name for p in plan.portfolio] == [
        "4S-FM", "2S", "3S-E"]
    assert [load_plan(p).name for p in load_plan("2S-R").portfolio] == ["2S", "3S-E", "4S-FM"]
    full = load_spec("robustness-full")
    assert full.samples == 1000 and full.strategy == rob.strategy


def test_unquoted_dotted_keys_are_the_same_keys(tmp_path):
    quoted = expand(load_spec(_spec(tmp_path, SMALL)))
    bare = SMALL.replace('"weights.qd"', "weights.qd").replace('"model.m"', "model.m")
    assert [i.key for i in expand(load_spec(_spec(tmp_path, bare)))] == [i.key for i in quoted]


@pytest.mark.parametrize(("text", "field", "what"), [
    ("colour = 1\n" + SMALL, "spec.toml: spec", "unknown key 'colour'"),
    (SMALL + "colour = 1\n", 'monte_carlo."colour"', "unknown override key"),
    (SMALL.replace('"contact.mu" = [0.8, 1.0]', '"contact.mu" = []'),
     'grid."contact.mu"', "empty axis"),
    (SMALL.replace("{ rel = 0.10 }", "{ gauss = 0.1 }"), 'monte_carlo."model.m"',
     "unknown distribution 'gauss'"),
    (SMALL.replace("{ rel = 0.10 }", "{ rel = 2 }"), 'monte_carlo."model.m"', "rel must be"),
    (SMALL.replace('"weights.qd"', '"weights.nope"'), 'grid."weights.nope"', "unknown axis"),
    (SMALL.replace("N = 40", "nope = 40"), 'base.set."nope"', "unknown override key"),
    (SMALL.replace('"weights.qd" = [0.05, 0.1]', '"weights.qd" = [-1.0]'),
     'grid."weights.qd"', "outside the allowed range"),
    (SMALL.replace("{ rel = 0.10 }", "{ uniform = [1, 2] }"), 'monte_carlo."model.m"',
     "holds a list of 5"),
    (SMALL.replace('task = "T4"', 'task = "T9"'), "base.task", "unknown task"),
    (SMALL.replace("A:F+C:2S", "A:F+C:9S"), "base.strategy", "9S"),
    (SMALL + '[simulate]\ncontroller = "pid"\n', "simulate.controller", "not one of open"),
    (SMALL + "[simulate]\ndt = 0.5\n", "simulate.dt", "outside the allowed range"),
    (SMALL + "[simulate]\nsamples = -1\n", "simulate.samples",
     "outside the allowed range [0, inf]"),
    (SMALL + "[simulate]\nkick = true\n", "simulate.kick", "expected a number"),
    (SMALL + "[resources]\ntimeout = 0\n", "resources.timeout", "outside the allowed range"),
    (SMALL + '[resources]\nisolation = "thread"\n', "resources.isolation", "not one of fork"),
    (SMALL + "[resources]\ncheck = 1\n", "resources.check", "expected true or false"),
    (SMALL + "[resources]\nworkers = 1\n", "resources", "unknown key 'workers'"),
    (SMALL.replace("samples = 2", "samples = -2"), "monte_carlo.samples",
     "outside the allowed range [0, inf]"),
    (SMALL + "[simulate]\nplant = 1\n", "simulate", "unknown key 'plant'"),
    (SMALL.replace("set = { N = 40 }", 'set = "N=40"'), "base.set", "expected a table"),
    ("grid = 3\n" + SMALL.replace('[grid]\n"weights.qd" = [0.05, 0.1]\n"contact.mu" = '
                                  '[0.8, 1.0]\n', ""), "spec.toml: grid", "expected a table"),
    (SMALL.replace("samples = 2", "samples = 0"), "monte_carlo.samples", "samples = 0"),
    (SMALL + "[resources]\ntimeout = inf\n", "resources.timeout", "must be finite"),
    (SMALL + "[resources]\nreports = -1\n", "resources.reports", "outside the allowed range"),
    (SMALL.replace("set = { N = 40 }", 'model = "none.toml"'), "base.model", "no such file"),
    ('description = 3\n' + SMALL, "spec.toml: description", "expected a string"),
])
def test_spec_errors_exit_2_naming_the_field_and_write_nothing(tmp_path, capsys, text, field,
                                                               what):
    path = _spec(tmp_path, text)
    out = tmp_path / "out"
    code, _, err = run_cli(["sweep", str(path), "--out", str(out)], capsys)
    assert code == 2, err
    assert len(err.strip().splitlines()) == 1 and field in err and what in err
    assert not out.exists()
    with pytest.raises(ConfigError):
        expand(load_spec(path))


def test_an_unknown_spec_name_lists_the_shipped_ones(tmp_path, capsys):
    code, _, err = run_cli(["sweep", "nope", "--out", str(tmp_path / "o")], capsys)
    assert code == 2 and "robustness" in err and "SPEC" in err


def test_a_portfolio_members_values_are_part_of_the_key(tmp_path):
    from getup.io.records import data_path

    member = tmp_path / "mine.toml"
    text = data_path("strategies", "2S.toml").read_text().replace('name = "2S"', 'name = "mine"')
    member.write_text(text)
    (tmp_path / "both.toml").write_text('name = "both"\nportfolio = ["mine.toml", "1S"]\n'
                                        'rule = "fallback"\n')
    strategy = f"A:F+C:{tmp_path / 'both.toml'}"
    key = make_item("T4", strategy, []).key
    member.write_text(text.replace("N = 30", "N = 40"))
    assert make_item("T4", strategy, []).key != key


def test_items_run_largest_grid_first(tmp_path, monkeypatch):
    """The longest solves start first, so that none starts last and idles the other workers;
    items of one size keep the spec's order."""
    import getup.sweep.run as run_mod

    submitted: list[str] = []

    class FakeEngine:
        def __init__(self, options):
            pass

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            return None

        def check_folder(self, out):
            pass

        def info(self):
            return {}

        def run(self, records, out, on_row, on_tick=None):
            submitted.extend(r["key"] for r in records)
            return False

    monkeypatch.setattr(run_mod, "Engine", FakeEngine)
    items = [make_item("T4", "A:F+C:2S", [f"N={n}"]) for n in (40, 200, 30, 200, 100)]
    items.append(make_item("T4", "A:F+C:2S", ["weights.qd=0.2"]))   # the task's N = 100
    run_mod.run_items(items, tmp_path / "out", run_mod.EngineOptions())
    sizes = {i.key: n for i, n in zip(items, (40, 200, 30, 200, 100, 100), strict=True)}
    assert [sizes[k] for k in submitted] == [200, 200, 100, 100, 40, 30]
    assert submitted[:2] == [items[1].key, items[3].key]
    assert submitted[2:4] == [items[4].key, items[5].key]


def test_spec_numbers_keep_the_type_they_are_written_in(tmp_path):
    """A [simulate] number is checked as a number but passed on as written, so the item's
    ``getup simulate`` arguments (and so its key) do not depend on the checking."""
    spec = load_spec(_spec(tmp_path, SMALL + "[simulate]\nsamples = 3\nkick = 1\n"))
    assert spec.simulate.args("RUN")[-6:] == ["--seed", "0", "--kick", "1", "--jobs", "1"]
    spec = load_spec(_spec(tmp_path, SMALL + "[simulate]\nsamples = 3\nkick = 1.0\n"))
    assert spec.simulate.args("RUN")[-4:] == ["--kick", "1.0", "--jobs", "1"]
    assert load_spec(_spec(tmp_path, SMALL + "[resources]\ntimeout = 60\n")).resources.timeout == 60


def test_a_journal_row_of_the_wrong_kinds_is_skipped_and_a_folder_refused(tmp_path):
    import json

    from getup.sweep.journal import Journal

    good = {"key": "k1", "status": "Solve_Succeeded", "success": True, "check": "pass",
            "iterations": 83, "wall_s": 2.5, "objective": 9.5, "run": "runs/k1",
            "stage_iterations": [40, 43]}
    bad = {**good, "status": [1], "iterations": "many"}
    (tmp_path / "journal.jsonl").write_bytes(
        b"\xff\xfe\n" + (json.dumps(good) + "\n" + json.dumps(bad) + "\n"
                       + json.dumps({**good, "key": ["k2"]}) + "\n").encode())
    assert Journal(tmp_path).read() == {"k1": good}
    (tmp_path / "journal.jsonl").unlink()
    (tmp_path / "journal.jsonl").mkdir()
    with pytest.raises(ConfigError, match="cannot read the sweep's journal"):
        Journal(tmp_path).read()


def test_a_simulate_items_key_hashes_the_equivalent_command_and_its_options_are_the_commands(
        tmp_path):
    """An item carries its ``[simulate]`` table as a record; its key still hashes the
    equivalent ``getup simulate`` arguments (so a journal of earlier items resumes), and the
    child's options are what the command line would read from them."""
    import dataclasses
    import hashlib
    import json

    from getup._version import __version__
    from getup.sweep.spec import Simulate

    spec = load_spec(_spec(tmp_path, SMALL + "[simulate]\ncontroller = \"tvlqr\"\n"
                                              "samples = 3\nkick = 1\n"))
    item = expand(spec)[0]
    table = Simulate(**dict(item.record()["simulate"]))
    assert table == spec.simulate
    args = ["--controller", "tvlqr", "--contact", "nominal", "--dt", "0.0025", "--samples", "3",
            "--seed", "0", "--kick", "1", "--jobs", "1"]
    assert spec.simulate.args("")[2:] == args
    record = {"task": item.task, "strategy": item.strategy, "set": list(item.set),
              "model": item.model, "poses": item.poses, "repeat": item.repeat,
              "digests": list(item.digests), "getup": __version__, "simulate": args}
    digest = hashlib.sha256(json.dumps(record, sort_keys=True).encode()).hexdigest()[:16]
    assert item.key == digest
    assert table.options() == {"controller": "tvlqr", "contact": "nominal", "dt": 0.0025,
                               "samples": 3, "seed": 0, "kick": 1.0, "jobs": 1}
    assert isinstance(table.options()["kick"], float)
    assert dataclasses.replace(table, samples=0).options() == {
        "controller": "tvlqr", "contact": "nominal", "dt": 0.0025}
