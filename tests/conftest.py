"""Shared fixtures: small real solves, made once per test session, through the library."""

import os
import sys
from pathlib import Path

import pytest

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(Path(__file__).parent))  # the helpers: cli_helpers, viz_fixtures


@pytest.fixture(scope="session")
def solve_small(tmp_path_factory):
    """Solve a task on a small grid once per (task, strategy, N).

    Returns (0 if solved else 1, the run folder), as ``getup solve`` would exit.
    """
    import getup

    cache = {}

    def get(task="T1", forces="A", contacts="F+C", stages="2S", N=30):
        key = (task, forces, contacts, stages, N)
        if key not in cache:
            out = tmp_path_factory.mktemp("runs") / f"{task}-{forces}-{contacts}-{stages}-{N}"
            outcome = getup.solve_task(getup.load_task(task, [f"N={N}"]),
                                       getup.load_strategy(forces, contacts, stages))
            cache[key] = (0 if outcome.success else 1, outcome.write(out))
        return cache[key]

    return get
