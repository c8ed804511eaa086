"""`getup solve` / `tasks` / `check` from the command line: exit codes, messages, files."""

import json
import os
import select
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from cli_helpers import run_cli
from getup.check import check_run
from getup.io.runs import read_run
from getup.solve.ipopt import SolverSettings, solve


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["solve", "T9"], "unknown task 'T9'"),
        (["solve", "T1", "--set", "colour=3"], "--set colour: unknown key"),
        (["solve", "T1", "--set", "T=-1"], "T: -1 is outside the allowed range"),
        (["solve", "T1", "--N", "2"], "N: 2 is outside the allowed range"),
        (["solve", "T1", "--set", "weights.u=[1, 2]"], "weights.u: expected 5 values"),
        (["solve", "T1", "--stages", "9S"], "unknown stage plan '9S'"),
        (["solve", "T1", "--forces", "X"], "invalid choice: 'X'"),
    ],
)
def test_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, args, words):
    out = tmp_path / "run"
    code, _, err = run_cli([*args, "--out", str(out)], capsys)
    assert code == 2
    last = err.strip().splitlines()[-1]  # argparse prints its usage above for its own errors
    assert last.startswith("getup") and "error:" in last and words in last
    assert "Traceback" not in err
    assert not out.exists()


def test_malformed_task_file_exits_2(tmp_path, capsys):
    bad = tmp_path / "mine.toml"
    bad.write_text("name = 'mine'\nT = [")
    code, _, err = run_cli(["solve", str(bad), "--out", str(tmp_path / "run")], capsys)
    assert code == 2 and "malformed TOML" in err and "mine.toml" in err
    assert not (tmp_path / "run").exists()


def test_help_lists_set_keys(capsys):
    code, out, _ = run_cli(["solve", "--help"], capsys)
    assert code == 0
    for key in ("weights.dqd", "bounds.u_max", "goal_tol", "T", "N"):
        assert key in out


def test_tasks_lists_the_four_tasks(capsys):
    code, out, _ = run_cli(["tasks"], capsys)
    assert code == 0
    for name, text in (("T1", "prone to standing"), ("T4", "standing to supine")):
        assert name in out and text in out
    assert "  2S     The paper's two-stage strategy" in out  # each plan with its summary


def test_existing_folder_is_kept_without_force(solve_small, capsys):
    _, folder = solve_small("T1", "A", "F+C", "2S", N=30)
    before = (folder / "summary.json").read_text()
    code, _, err = run_cli(["solve", "T1", "--N", "30", "--out", str(folder)], capsys)
    assert code == 2 and "exists (use --force" in err
    assert (folder / "summary.json").read_text() == before


def test_failed_solve_writes_folder_and_exits_1(tmp_path, capsys):
    plan = tmp_path / "short.toml"
    plan.write_text('name = "short"\ndescription = "too few iterations"\n'
                    '[[stages]]\nname = "dynamic"\nmodel = "dynamic"\nmax_iter = 3\n')
    out = tmp_path / "run"
    code, stdout, _ = run_cli(["solve", "T1", "--N", "30", "--stages", str(plan), "--out",
                               str(out), "--quiet"], capsys)
    assert code == 1
    assert "Maximum_Iterations_Exceeded" in stdout
    run = read_run(out)
    assert run.summary["success"] is False
    assert run.summary["stages"][0]["status"] == "Maximum_Iterations_Exceeded"
    assert run.summary["stages"][0]["iterations"] == 3


def test_check_passes_and_fails(solve_small, tmp_path, capsys):
    _, folder = solve_small("T1", "A", "F+C", "2S", N=30)
    code, out, _ = run_cli(["check", str(folder)], capsys)
    assert code == 0 and "all checks pass" in out and "dynamic defect (6b)" in out
    # Tamper with one torque: the dynamics no longer hold and check says so.
    bad = tmp_path / "tampered"
    bad.mkdir()
    for name in ("summary.json", "warmstart.npz"):
        (bad / name).write_bytes((folder / name).read_bytes())
    data = dict(np.load(folder / "trajectory.npz"))
    data["u"][5, 2] += 10.0
    np.savez(bad / "trajectory.npz", **data)
    code, out, _ = run_cli(["check", str(bad)], capsys)
    assert code == 1 and "FAIL dynamic defect (6b)" in out


def test_check_of_a_broken_folder_exits_2(tmp_path, capsys):
    (tmp_path / "summary.json").write_text("{not json")
    code, _, err = run_cli(["check", str(tmp_path)], capsys)
    assert code == 2 and "corrupted JSON" in err


def _read_until(fd: int, word: bytes, timeout: float) -> bytes:
    """Bytes read from ``fd`` until ``word`` appears (or EOF, or ``timeout`` s pass)."""
    seen, deadline = b"", time.monotonic() + timeout
    while word not in seen and time.monotonic() < deadline:
        ready, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
        chunk = os.read(fd, 4096) if ready else b""
        if ready and not chunk:
            break  # EOF: the process ended
        seen += chunk
    return seen


def test_ctrl_c_stops_cleanly(tmp_path):
    out = tmp_path / "run"
    # A terminal-like stderr makes the live status line show IPOPT's iterations.
    env = {**os.environ, "OMP_NUM_THREADS": "1", "TTY_COMPATIBLE": "1", "TERM": "xterm",
           "COLUMNS": "200"}
    proc = subprocess.Popen([sys.executable, "-m", "getup", "solve", "T2", "--stages", "1S",
                             "--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env=env)
    first = proc.stdout.readline().decode()  # printed once the task is loaded
    assert first.startswith("getup solve T2")
    # Wait for the first progress line (IPOPT is iterating), however long the build takes.
    seen = _read_until(proc.stderr.fileno(), b"iter ", timeout=120)
    assert b"iter " in seen and proc.poll() is None, seen.decode(errors="replace")
    proc.send_signal(signal.SIGINT)
    stdout, _ = proc.communicate(timeout=60)
    stdout = stdout.decode()
    assert proc.returncode == 130, stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stages"][-1]["status"] == "User_Requested_Stop"  # IPOPT's own status
    assert summary["interrupted"].startswith("at stage 1 (dynamic), inside IPOPT's iterations")
    assert summary["success"] is False


def test_a_sigint_to_a_portfolio_alone_reaches_its_plans(tmp_path):
    """``kill -INT`` of the parent only (not its process group, as a terminal's Ctrl-C):
    the plans are passed the signal, stop at the end of their iteration, and the run is
    written with ``interrupted``."""
    out = tmp_path / "run"
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "getup", "solve", "T1", "--stages", "P-FM",
                             "--N", "200", "--out", str(out)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, env=env)
    assert proc.stdout.readline().decode().startswith("getup solve T1")
    time.sleep(4.0)  # both plans are past their first stage (N = 200 takes ~40 s)
    proc.send_signal(signal.SIGINT)
    stdout, _ = proc.communicate(timeout=60)
    assert proc.returncode == 130, stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"].startswith("at stage") and summary["success"] is False
    results = summary["strategy"]["portfolio"]["results"]
    assert [r["success"] for r in results] == [False, False]


def test_warm_started_solution_reconverges_quickly(solve_small):
    from getup.io.task import load_task
    from getup.model.params import load_contact, load_model
    from getup.ocp.problem import Problem
    from getup.ocp.stage import Formulation, static_torques

    model, cp, task = load_model(), load_contact("nominal"), load_task("T1", ["N=30"])
    u0 = tuple(static_torques(model, cp, (1, 4, 5), np.asarray(task.q_start)))
    P = Problem(model, task, Formulation("A", (1, 4, 5), True, 30, cp, u0))
    bounds = {"lbx": P.lbx, "ubx": P.ubx, "lbg": P.lbg, "ubg": P.ubg}
    g = read_run(solve_small("T1", "A", "F+C", "1S", N=30)[1]).traj
    x0 = P.pack(g["q"], g["qd"], g["u"], g["fc"])
    cold = solve(P.nlp, bounds, x0, SolverSettings(), functions=P.functions)
    warm = solve(P.nlp, bounds, cold.x, SolverSettings(warm_start=True), lam_x0=cold.lam_x,
                 lam_g0=cold.lam_g, functions=P.functions)
    # From its own solution and multipliers IPOPT needs a few iterations (2 with IPOPT
    # 3.14), far fewer than the cold start from the same primal point (39).
    assert warm.success and warm.iterations <= 10 and warm.iterations < cold.iterations / 3
    assert warm.objective == pytest.approx(cold.objective, rel=1e-6)


def _plan(tmp_path, name, on_failure, first_max_iter=3, warm="primal"):
    path = tmp_path / f"{name}.toml"
    path.write_text(
        f'name = "{name}"\ndescription = "test plan"\non_failure = "{on_failure}"\n'
        f'[[stages]]\nname = "pseudo-static"\nmodel = "static"\nN = 30\ncontact = "relaxed"\n'
        f'max_iter = {first_max_iter}\n'
        f'[[stages]]\nname = "dynamic"\nmodel = "dynamic"\nwarm_start = "{warm}"\n')
    return str(path)


def test_failed_first_stage_is_reported_and_handled_as_the_plan_says(tmp_path, capsys):
    out = tmp_path / "stop"
    code, _, _ = run_cli(["solve", "T1", "--N", "30", "--stages", _plan(tmp_path, "s", "stop"),
                          "--out", str(out), "--quiet"], capsys)
    summary = read_run(out).summary
    assert code == 1 and len(summary["stages"]) == 1 and summary["success"] is False
    out = tmp_path / "restart"
    code, _, _ = run_cli(["solve", "T1", "--N", "30", "--stages",
                          _plan(tmp_path, "r", "restart"), "--out", str(out), "--quiet"], capsys)
    summary = read_run(out).summary
    assert code == 0 and [s["status"] for s in summary["stages"]] == [
        "Maximum_Iterations_Exceeded", "Solve_Succeeded"]
    assert summary["strategy"]["fallback"] == [
        "stage pseudo-static failed (Maximum_Iterations_Exceeded): the next stage restarted "
        "from the initial guess"]
    # The dynamic stage started from the initial guess, and warmstart.npz says so.
    from getup.io.task import load_task
    from getup.ocp.guess import linear_guess

    guess, warm = linear_guess(load_task("T1", ["N=30"]), 30), read_run(out).warm
    for key in ("t", "q", "qd"):
        np.testing.assert_allclose(warm[key], guess[key], atol=1e-12, err_msg=key)


def _first_iterate_lg_mu(log: str) -> float:
    """lg(mu) of iteration 0 in an IPOPT log."""
    lines = log.splitlines()
    row = lines[next(i for i, line in enumerate(lines) if line.startswith("iter")) + 1]
    assert row.split()[0] == "0", row
    return float(row.split()[4])


def test_primal_dual_warm_start_option_runs(tmp_path, capsys):
    out = tmp_path / "pd"
    plan = _plan(tmp_path, "pd", "continue", first_max_iter=3000, warm="primal-dual")
    code, _, _ = run_cli(["solve", "T1", "--N", "30", "--stages", plan, "--out", str(out),
                          "--quiet"], capsys)
    summary = read_run(out).summary
    assert code == 0 and summary["success"] and summary["strategy"]["fallback"] == []
    # The dynamic stage really was warm-started primal-dual: IPOPT's warm-start options are
    # recorded, and its first iterate has the warm-start barrier mu = 1e-6, not 0.1.
    options = summary["provenance"]["solver_options"]
    assert options["warm_start_init_point"] == "yes" and options["mu_init"] == 1e-6
    assert _first_iterate_lg_mu((out / "ipopt-stage2.log").read_text()) == -6.0
    assert _first_iterate_lg_mu((out / "ipopt-stage1.log").read_text()) == -1.0


def test_poses_write_goes_to_the_task_file_given(tmp_path, capsys):
    from getup.io.records import data_path
    from getup.io.task import load_task
    from getup.model.params import load_contact, load_model
    from getup.solve.poses import task_poses

    shipped = data_path("tasks", "T3.toml")
    before = shipped.read_bytes()
    mine = tmp_path / "mine.toml"
    text = shipped.read_text().replace('name = "T3"', 'name = "mine"')
    nominal = next(ln for ln in text.splitlines() if ln.startswith("q_start_nominal = "))
    line = next(ln for ln in text.splitlines() if ln.startswith("q_start = "))
    mine.write_text(text.replace(line, nominal.replace("q_start_nominal", "q_start")))
    code, out, err = run_cli(["poses", str(mine), "--write"], capsys)
    assert code == 0, err
    assert str(mine) in out
    start, goal = task_poses(load_model(), load_contact("nominal"), load_task(str(mine)))
    task = load_task(str(mine))
    np.testing.assert_allclose(task.q_start, start, atol=1e-6)
    np.testing.assert_allclose(task.q_goal, goal, atol=1e-6)
    assert shipped.read_bytes() == before


@pytest.mark.parametrize("where", ["problem", "solver"])
def test_ctrl_c_while_a_later_stage_builds_keeps_the_solved_stages(tmp_path, monkeypatch,
                                                                    capsys, where):
    import casadi as ca

    import getup.solve.runner as runner

    target, name = (runner, "_build_problem") if where == "problem" else (ca, "nlpsol")
    real = getattr(target, name)
    calls = []

    def second_call_interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:  # the dynamic stage of 2S
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(target, name, second_call_interrupted)
    out = tmp_path / "run"
    code, stdout, _ = run_cli(["solve", "T4", "--N", "30", "--stages", "2S", "--out", str(out),
                               "--quiet"], capsys)
    assert code == 130 and "interrupted" in stdout
    run = read_run(out)
    assert run.summary["interrupted"] == "at stage 2 (dynamic), outside IPOPT's iterations"
    assert [s["name"] for s in run.summary["stages"]] == ["pseudo-static"]
    assert run.summary["success"] is False and run.warm is None
    assert all(r.ok for r in check_run(run))  # the pseudo-static solution, checked as such


def test_ctrl_c_before_any_stage_solved_writes_nothing(tmp_path, monkeypatch, capsys):
    import getup.solve.runner as runner

    def build(*args):
        raise KeyboardInterrupt

    monkeypatch.setattr(runner, "_build_problem", build)
    out = tmp_path / "run"
    code, _, err = run_cli(["solve", "T4", "--N", "30", "--out", str(out), "--quiet"], capsys)
    assert code == 130 and "interrupted" in err and not out.exists()


def test_a_run_that_cannot_be_written_after_the_solve_is_saved_beside(tmp_path, monkeypatch,
                                                                      capsys):
    import getup.solve.outcome as outcome
    from getup.io.runs import RunDestinationError

    real, calls = outcome.write_run, []

    def taken_meanwhile(folder, *args, **kwargs):
        calls.append(folder)
        if len(calls) == 1:
            raise RunDestinationError(f"{folder}: exists and is not a run folder")
        return real(folder, *args, **kwargs)

    monkeypatch.setattr(outcome, "write_run", taken_meanwhile)
    out = tmp_path / "run"
    code, _, err = run_cli(["solve", "T4", "--N", "30", "--out", str(out), "--quiet"], capsys)
    assert code == 1 and "could not be written after the solve" in err
    spare = calls[1]
    assert spare.parent == tmp_path and spare.name.startswith("run-unsaved-")
    assert str(spare) in err and read_run(spare).summary["success"] is True


def test_a_margin_set_may_name_the_plan_and_stages_wins(tmp_path, capsys):
    """`stages` in a margin set is the plan of `getup solve --margins` unless --stages is
    given; an unknown one is blamed on --margins and nothing is written."""
    margins = tmp_path / "m.toml"
    margins.write_text('cop = "paper"\n[tasks.T4]\nstages = "2S"\n')
    out = tmp_path / "run"
    code, said, _ = run_cli(["solve", "T4", "--N", "30", "--margins", str(margins), "--out",
                             str(out), "--quiet"], capsys)
    assert code == 0 and "with A,F+C,2S," in said
    summary = json.loads((out / "summary.json").read_text())
    assert [s["name"] for s in summary["stages"]] == ["pseudo-static", "dynamic"]
    assert "stages" not in summary["margins"]     # the plan is the run's strategy
    code, said, _ = run_cli(["solve", "T4", "--N", "40", "--margins", str(margins),
                             "--stages", "3S-E", "--out", str(out), "--force", "--quiet"],
                            capsys)
    assert code == 0 and "with A,F+C,3S-E," in said
    margins.write_text('stages = "9S"\n')
    code, _, err = run_cli(["solve", "T4", "--margins", str(margins), "--out",
                            str(tmp_path / "other")], capsys)
    assert code == 2 and "--margins" in err and "stages: unknown stage plan '9S'" in err
    assert not (tmp_path / "other").exists()


def test_poses_take_the_law_a_solve_was_warned_about(tmp_path, capsys):
    """A stiffer law breaks T1's shipped start pose: the solve's warning names the exact
    ``getup poses`` command (with the same --set), and that command's poses balance."""
    from getup.io.records import data_path
    from getup.io.task import load_task
    from getup.model.balance import unbalanced
    from getup.model.params import load_contact, load_model
    from getup.solve.overrides import apply_contact

    code, _, err = run_cli(["solve", "T1", "--set", "contact.kappa=3e5", "--N", "30",
                            "--stages", "1S", "--out", str(tmp_path / "k1")], capsys)
    assert "q_start is not a static equilibrium of this body and contact law" in err
    assert "getup poses mine.toml --set contact.kappa=3e5 --write" in err
    mine = tmp_path / "mine.toml"
    mine.write_text(data_path("tasks", "T1.toml").read_text().replace('name = "T1"',
                                                                       'name = "mine"'))
    code, out, err = run_cli(["poses", str(mine), "--set", "contact.kappa=3e5", "--write"],
                             capsys)
    assert code == 0 and f"wrote the start and goal poses into {mine}" in out, err
    law = apply_contact(load_contact("nominal"), [("kappa", 3e5)])
    task = load_task(str(mine))
    assert unbalanced(load_model(), law, task.active_contacts, task.q_start,
                      task.bounds.u_max) is None
    code, _, err = run_cli(["poses", "T1", "--set", "N=30"], capsys)
    assert code == 2 and "--set N: getup poses takes model.* and contact.* keys only" in err
    code, _, err = run_cli(["poses", "T1", "--set", "contact.kappa=3e5", "--write"], capsys)
    assert code == 2 and "copy it to a .toml of yours" in err


def test_a_rest_margin_set_replaces_the_lying_pose_and_says_so(tmp_path, capsys):
    """``rest_gap``: `getup solve --margins` plans from the rest pose of
    :func:`getup.solve.poses.rest_poses` (recorded as the run's q_goal) and prints it; the
    standing start stays the task's; an impossible rest pose is one line, exit 2, nothing
    written."""
    from getup.io.margins import load_margins
    from getup.io.task import load_task
    from getup.model.params import load_contact, load_model
    from getup.solve.poses import rest_poses

    margins = tmp_path / "m.toml"
    margins.write_text("rest_gap = 0.001\nrest_fn_min = 200.0\nrest_cop_margin = 0.03\n"
                       "clearance = 0.015\n")
    out = tmp_path / "run"
    code, said, _ = run_cli(["solve", "T4", "--N", "30", "--stages", "2S", "--margins",
                             str(margins), "--out", str(out), "--quiet"], capsys)
    task = load_task("T4", ["N=30"])
    _, q_goal = rest_poses(load_model(), load_contact("nominal"), task,
                           load_margins(margins, "T4"))
    summary = json.loads((out / "summary.json").read_text())
    assert "q_goal: a rest state on a rigid floor (margins m)" in said
    assert "q_start: a rest state" not in said
    assert summary["q_goal"] == list(q_goal) != list(task.q_goal)
    assert summary["q_start"] == list(task.q_start)
    assert summary["margins"]["rest_gap"] == 0.001
    margins.write_text("rest_gap = 0.001\nrest_fn_min = 690.0\n")
    code, _, err = run_cli(["solve", "T4", "--N", "30", "--margins", str(margins), "--out",
                            str(tmp_path / "other")], capsys)
    assert code == 2 and "margins hard-floor" not in err and "margins m: rest_gap" in err
    assert "rest_gap" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "other").exists()
