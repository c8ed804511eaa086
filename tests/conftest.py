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


@pytest.fixture(scope="module")
def synthetic_run_dir(tmp_path_factory):
    """A two-stage synthetic run (N = 12, T = 2 s) with a warm start and torque bounds."""
    from viz_fixtures import make_run

    return make_run(tmp_path_factory.mktemp("runs") / "t1", N=12, T=2.0,
                    bounds={"u_max": [150.0, 200.0, 200.0, 60.0, 40.0]})
