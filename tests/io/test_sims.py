"""Simulation and Monte-Carlo folders: the readers refuse what they cannot use, in one line."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from getup.io.runs import RunFormatError
from getup.io.sims import read_montecarlo, read_simulation
from viz_fixtures import make_run, make_simulation


@pytest.fixture(scope="module")
def sim_dir(tmp_path_factory):
    run = make_run(tmp_path_factory.mktemp("sims") / "run")
    return make_simulation(run)


def _summary(folder, **changes):
    path = folder / "summary.json"
    path.write_text(json.dumps({**json.loads(path.read_text()), **changes}))


def _arrays(folder, **changes):
    with np.load(folder / "simulation.npz") as data:
        arrays = {k: data[k] for k in data.files}
    arrays.update({k: f(arrays[k]) for k, f in changes.items()})
    np.savez(folder / "simulation.npz", **arrays)


def _plant(folder, **changes):
    plant = json.loads((folder / "summary.json").read_text())["plant"]
    _summary(folder, plant={**plant, **changes})


@pytest.mark.parametrize(("edit", "words"), [
    (lambda f: _summary(f, success="no"), "success: expected true or false"),
    (lambda f: _summary(f, max_error=float("nan")), "max_error: must be finite"),
    (lambda f: _summary(f, controller="qp"), "controller: expected an object"),
    (lambda f: _summary(f, fall="tip"), "fall: expected null or an object"),
    (lambda f: _summary(f, touches_outside_F="5"), "touches_outside_F"),
    (lambda f: _plant(f, dt=0), "plant.dt: 0 is outside"),
    (lambda f: _plant(f, model={"a": 1}), "plant.model"),
    (lambda f: (f / "summary.json").unlink() or (f / "summary.json").mkdir(), "is a folder"),
    (lambda f: (f / "simulation.npz").write_bytes(b"PK\x03\x04"), "not a readable .npz"),
    (lambda f: _arrays(f, t=lambda t: t[::-1].copy()), "simulation.npz: t: starts at"),
    (lambda f: _arrays(f, q=lambda q: q[:-1]), "q has shape"),
], ids=["success", "nan-error", "controller", "fall", "touches", "dt", "model", "folder",
        "truncated", "t-backwards", "shape"])
def test_read_simulation_refuses(sim_dir, tmp_path, edit, words):
    folder = tmp_path / "qp"
    shutil.copytree(sim_dir, folder)
    edit(folder)
    with pytest.raises(RunFormatError) as caught:
        read_simulation(folder)
    assert words in str(caught.value)


def _mc(folder, **changes):
    results = {"format": "getup.mc/1", "run": "r", "controller": {"kind": "qp"}, "n": 1,
               "seed": 0, "kick": 0.2, "success_rate": 1.0, "ci95": [0.2, 1.0],
               "success_rate_recoverable": None, "wall_s": 1.0, "provenance": {},
               "samples": [{"index": 0, "perturbation": {"mu": 1.0}, "success": True,
                            "fall": None, "max_error": 0.1, "final_error": 0.01,
                            "error_trace": {"dt": 0.05, "max_error": [0.0, 0.1]}}]}
    folder.mkdir(exist_ok=True)
    (folder / "results.json").write_text(json.dumps({**results, **changes}))
    return folder


@pytest.mark.parametrize(("changes", "words"), [
    ({"samples": "all"}, "samples: expected a list"),
    ({"samples": [1]}, "samples[0]: expected an object"),
    ({"ci95": [0.5]}, "ci95: expected a list of 2 numbers"),
    ({"n": -1}, "n: expected an integer >= 0"),
    ({"kick": "big"}, "kick: expected a number"),
    ({"samples": [{"success": True, "perturbation": {}, "error_trace": {"dt": 0}}]},
     "samples[0].error_trace.dt"),
])
def test_read_montecarlo_refuses(tmp_path, changes, words):
    assert read_montecarlo(_mc(tmp_path / "good"))["n"] == 1
    with pytest.raises(RunFormatError) as caught:
        read_montecarlo(_mc(tmp_path / "bad", **changes))
    assert words in str(caught.value) and "results.json" in str(caught.value)
