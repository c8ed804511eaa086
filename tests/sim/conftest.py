"""The small run the simulation tests play: T2 (A, F+C, 2S) on N = 40, solved once a module."""

import pytest


@pytest.fixture(scope="module")
def small_run(solve_small):
    code, out = solve_small("T2", N=40)
    assert code == 0
    return out


@pytest.fixture(scope="module")
def setting(small_run):
    from getup.sim.simulate import load_setting

    return load_setting(small_run)
