"""The solver module: IPOPT's log and live progress are captured whatever sys.stdout is."""

import io
import sys

import casadi as ca
import numpy as np

from getup.solve.ipopt import SolverSettings, solve


def test_log_and_progress_are_captured_when_stdout_is_replaced(monkeypatch):
    # A live display (rich) replaces sys.stdout; CasADi prints IPOPT's log through it.
    fake = io.StringIO()
    monkeypatch.setattr(sys, "stdout", fake)
    x = ca.MX.sym("x", 2)
    nlp = {"x": x, "f": (x[0] - 1) ** 2 + 100 * (x[1] - x[0] ** 2) ** 2, "g": x[0] + x[1]}
    bounds = {"lbx": -np.inf * np.ones(2), "ubx": np.inf * np.ones(2), "lbg": [-10.0],
              "ubg": [10.0]}
    seen = []
    res = solve(nlp, bounds, np.array([-1.2, 1.0]), SolverSettings(),
                progress=lambda it, f, pr, du: seen.append(it))
    assert res.success and np.allclose(res.x, [1.0, 1.0], atol=1e-5)
    assert seen[0] == 0 and seen[-1] == res.iterations
    assert "EXIT: Optimal Solution Found." in res.log
    assert fake.getvalue() == ""
    assert sys.stdout is fake
