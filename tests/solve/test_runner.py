"""Solving small problems end to end: every scheme converges and passes `getup check`."""

import json

import casadi as ca
import numpy as np
import pytest

import getup
from getup.check import check_run
from getup.io.runs import FORMAT, RunFormatError, expected_shapes, read_run
from getup.model.params import ContactParams, ModelParams
from getup.ocp.transcription import embedded_defect_function


@pytest.mark.parametrize(("forces", "contacts", "stages"),
                         [("E", "F", "1S"), ("A", "F", "1S"), ("A", "F+C", "1S"),
                          ("A", "F+C", "2S")])
def test_small_problems_converge_and_pass_check(solve_small, forces, contacts, stages):
    code, folder = solve_small("T1", forces, contacts, stages, N=30)
    assert code == 0
    run = read_run(folder)
    assert run.summary["success"] is True
    failed = [r.line() for r in check_run(run) if not r.ok]
    assert not failed, failed
    # Every stage reached IPOPT's own optimality test.
    assert all(s["status"] == "Solve_Succeeded" for s in run.summary["stages"])


def test_run_folder_follows_spec(solve_small):
    _, folder = solve_small("T1", "A", "F+C", "2S", N=30)
    run = read_run(folder)
    s = run.summary
    assert s["format"] == FORMAT and s["task"] == "T1" and s["N"] == 30
    assert s["strategy"]["forces"] == "A" and s["strategy"]["contacts"] == "F+C"
    assert s["strategy"]["stages"] == "2S"
    assert s["active_contacts"] == [1, 4, 5]
    assert set(s["contact"]) == {"kappa", "f0", "xdot_hat", "mu"}
    assert set(s["model"]) == {"a", "c", "m", "I", "h0", "a0f", "a0b", "g"}
    assert [st["N"] for st in s["stages"]] == [30, 30]
    for st in s["stages"]:
        assert {"status", "success", "iterations", "wall_s", "objective", "N"} <= set(st)
    assert s["iterations"] == sum(st["iterations"] for st in s["stages"])
    assert {"getup", "casadi", "ipopt", "linear_solver", "python", "platform", "date"} <= set(
        s["provenance"])
    assert s["provenance"]["linear_solver"] == "mumps"
    for key, shape in expected_shapes(30).items():
        assert run.traj[key].shape == shape
    assert run.warm is not None and run.warm["q"].shape == (31, 5)
    # P is the forward kinematics of q: the hand is a5 from the elbow.
    P = run.traj["P"]
    assert np.allclose(np.linalg.norm(P[:, 5] - P[:, 4], axis=1), 0.355)
    # Inactive contacts carry no force.
    assert np.all(run.traj["fc"][:, [1, 2], :] == 0.0)


def test_reader_refuses_unknown_format(solve_small, tmp_path):
    _, folder = solve_small("T1", "A", "F+C", "2S", N=30)
    bad = tmp_path / "bad"
    bad.mkdir()
    for name in ("trajectory.npz", "warmstart.npz"):
        (bad / name).write_bytes((folder / name).read_bytes())
    summary = json.loads((folder / "summary.json").read_text())
    summary["format"] = "getup.run/99"
    (bad / "summary.json").write_text(json.dumps(summary))
    with pytest.raises(RunFormatError, match="unknown run format"):
        read_run(bad)


def test_optimal_controls_resimulate(solve_small):
    """Re-simulating the optimal torques with the implicit midpoint rule and the contact law
    embedded reproduces the planned motion (open loop, so only over the first intervals:
    the paper notes that open-loop integration eventually diverges)."""
    _, folder = solve_small("T1", "A", "F+C", "2S", N=30)
    run = read_run(folder)
    s = run.summary
    model = ModelParams(**{k: tuple(v) if isinstance(v, list) else v
                           for k, v in s["model"].items()})
    F = embedded_defect_function(model, ContactParams(**s["contact"]), tuple(s["active_contacts"]))
    h = s["T"] / s["N"]
    x1, p = ca.SX.sym("x1", 10), ca.SX.sym("p", 15)
    res = F(p[:5], p[5:10], x1[:5], x1[5:], p[10:], h)
    step = ca.Function("step", [x1, p], [res, ca.jacobian(res, x1)])
    q, qd, u = run.traj["q"], run.traj["qd"], run.traj["u"]
    x = np.r_[q[0], qd[0]]
    errors = []
    for k in range(6):
        nxt = np.r_[q[k + 1], qd[k + 1]] + 1e-3  # start Newton off the answer
        for _ in range(50):
            r, J = step(nxt, np.r_[x, u[k]])
            r = np.array(r).ravel()
            if np.abs(r).max() < 1e-10:
                break
            nxt = nxt - np.linalg.solve(np.array(J), r)
        x = nxt
        errors.append(np.abs(x[:5] - q[k + 1]).max())
    # The plan satisfies (6) to IPOPT's tolerance; the open-loop error grows from there
    # (measured here: 7e-16, 2e-10, 3e-9, 2e-8, 1.5e-7, 1.5e-7 rad over the first six 0.17 s
    # steps; at N = 20 the error reached 1e-5 rad by step 6 and the motion then departed).
    assert errors[0] < 1e-9
    assert max(errors) < 1e-4, errors


def test_jit_falls_back_without_a_compiler(monkeypatch, tmp_path):
    """A stage that asks for JIT still solves when compiling fails, and says so."""
    def no_compiler(*args, **kwargs):
        raise RuntimeError("jit: no C compiler on PATH (test)")

    monkeypatch.setattr("getup.ocp.problem.compiled_recipe", no_compiler)
    monkeypatch.setattr("getup.ocp.assembly.compiled_recipe", no_compiler)
    outcome = getup.solve_task(getup.load_task("T1", ["N=30"]), getup.load_strategy(stages="1S"))
    run = getup.read_run(outcome.write(tmp_path / "run"))
    assert run.summary["success"]
    assert run.summary["stages"][0]["jit"].startswith("unavailable: jit: no C compiler")


def test_a_stage_only_below_final_runs_only_before_a_finer_grid(tmp_path):
    """The N = 40 step runs before a final N = 50 and is left out (law and all) before N = 30."""
    path = tmp_path / "mesh.toml"
    path.write_text('name = "mesh"\n\n[[stages]]\nname = "step"\nmodel = "dynamic"\nN = 40\n'
                    'contact = "nominal"\nonly_below_final = true\n\n[[stages]]\nname = "final"\n'
                    'model = "dynamic"\ncontact = "nominal"\nwarm_start = "primal-dual"\n')
    strategy = getup.load_strategy("A", "F+C", str(path))
    laws = [getup.load_contact("nominal"), getup.load_contact("nominal")]
    short = getup.solve_task(getup.load_task("T1", ["N=30"]), strategy, contacts=laws)
    assert [s["name"] for s in short.summary["stages"]] == ["final"] and short.summary["success"]
    long = getup.solve_task(getup.load_task("T1", ["N=50"]), strategy, contacts=laws)
    assert [(s["name"], s["N"]) for s in long.summary["stages"]] == [("step", 40), ("final", 50)]
    assert long.summary["success"]
