"""Shared fixtures: small real solves, made once per test session."""

import os

import pytest

os.environ.setdefault("OMP_NUM_THREADS", "1")


@pytest.fixture(scope="session")
def solve_small(tmp_path_factory):
    """Solve a task on a small grid once per (task, strategy, N); returns the run folder."""
    from getup.cli.solve import run_solve

    cache = {}

    def get(task="T1", forces="A", contacts="F+C", stages="2S", N=30):
        key = (task, forces, contacts, stages, N)
        if key not in cache:
            out = tmp_path_factory.mktemp("runs") / f"{task}-{forces}-{contacts}-{stages}-{N}"
            code = run_solve(task, forces=forces, contacts=contacts, stages=stages,
                             overrides=[f"N={N}"], out=str(out), quiet=True)
            cache[key] = (code, out)
        return cache[key]

    return get
