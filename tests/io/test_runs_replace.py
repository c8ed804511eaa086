"""Overwriting a run folder (--force) never loses the old run when the rename fails."""

from __future__ import annotations

import os

import pytest

from getup.io import runs as runio
from getup.io.runs import read_run, write_run


def test_failed_overwrite_puts_the_previous_run_back(solve_small, tmp_path, monkeypatch):
    run = read_run(solve_small("T1", "A", "F+C", "2S", N=30)[1])
    target = write_run(tmp_path / "run", run.summary, run.traj, run.warm)
    before = (target / "summary.json").read_text()
    real_replace, calls = os.replace, []

    def flaky_replace(src, dst):
        calls.append((src, dst))
        if len(calls) == 2:  # moving the new folder into place
            raise OSError("disk went away")
        return real_replace(src, dst)

    monkeypatch.setattr(runio.os, "replace", flaky_replace)
    changed = dict(run.summary, task="changed")
    with pytest.raises(OSError, match="disk went away"):
        write_run(target, changed, run.traj, run.warm, force=True)
    monkeypatch.undo()
    assert (target / "summary.json").read_text() == before
    assert read_run(target).summary["task"] == run.summary["task"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no stray temp folders
