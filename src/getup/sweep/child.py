"""What one item's child process does: recompute the poses if asked, solve (the library's
:func:`getup.solve.setup.setup_solve`, what ``getup solve`` does), check, and simulate
(:func:`getup.sim.setup.setup_simulation`, what ``getup simulate`` does).

:func:`run` is the body of the child (forked by :mod:`getup.sweep.forkserver`, or a fresh
``python -m getup.sweep.child REQUEST.json``). Its output goes to the item's log; what it
found goes to ``request["facts"]`` as one JSON object: exit_code, poses (recomputed q_start
and q_goal, rad) or pose_error, check_passed, checks_failed, check_s, report_s, and with a
``[simulate]`` table simulation (what the simulation or Monte Carlo gave) and simulate_s.
"""

from __future__ import annotations

import json
import shlex
import sys
import time
from pathlib import Path
from typing import Any

from getup.sweep.spec import Simulate


def solve_args(item: dict[str, Any], folder: str | Path,
               extra: list[str] | None = None) -> list[str]:
    """The ``getup solve`` arguments of an item (after ``getup``), writing to ``folder``.

    Parameters
    ----------
    item : dict
        An item record (:meth:`getup.sweep.items.Item.record`): ``task``, ``strategy``,
        ``set`` and ``model``.
    folder : str or Path
        The run folder (``--out``).
    extra : list of str, optional
        Further ``--set`` overrides, after the item's own.

    Returns
    -------
    list of str
    """
    forces, contacts, stages = item["strategy"].split(":", 2)
    args = ["solve", item["task"], "--forces", forces, "--contacts", contacts, "--stages",
            stages, "--out", str(folder), "--force", "--quiet"]
    for text in [*item["set"], *(extra or [])]:
        args += ["--set", text]
    if item.get("model"):
        args += ["--model", item["model"]]
    return args


def _poses(item: dict[str, Any]) -> list[str]:
    """``q_start=[...]`` and ``q_goal=[...]`` overrides: the task's static equilibria for the
    item's body and final-stage law (as ``getup poses`` computes them).

    Raises
    ------
    RuntimeError
        No equilibrium near a nominal pose.
    """
    from getup.solve.poses import task_poses
    from getup.sweep.items import Item, check_item, toml_value

    fields = {k: item[k] for k in ("task", "strategy", "model")}
    task, model, laws = check_item(Item(**fields, set=tuple(item["set"])))
    start, goal = task_poses(model, laws[-1], task)
    return [f"q_start={toml_value([float(v) for v in start])}",
            f"q_goal={toml_value([float(v) for v in goal])}"]


def _check(folder: Path, report: bool) -> dict[str, Any]:
    from getup.check import check_run
    from getup.io.runs import RunFormatError, read_run

    t0 = time.perf_counter()
    try:
        run = read_run(folder)
        results = check_run(run)
    except RunFormatError as exc:  # includes a summary the checker cannot judge
        print(f"getup sweep: not checked: {exc}")
        return {}
    for r in results:
        print("  " + r.line())
    failed = [r.name for r in results if not r.ok]
    facts: dict[str, Any] = {"check_passed": not failed, "checks_failed": failed,
                             "check_s": time.perf_counter() - t0}
    if report:
        from getup.viz.report import write_report

        t1 = time.perf_counter()
        write_report([run], folder / "report.html")
        facts["report_s"] = time.perf_counter() - t1
    return facts


def _simulate(folder: Path, table: Simulate) -> dict[str, Any]:
    """Play the solved plan on the simulated plant as ``getup simulate`` does
    (:func:`getup.sim.setup.setup_simulation` with the ``[simulate]`` table's options),
    printing what the command prints; what it gave.

    Returns ``simulation``: exit_code and {success, fall, max_error} of one simulation, or
    {success_rate, ci95, n} of a Monte Carlo, or {error} when it wrote nothing; and the
    seconds it took.
    """
    from getup.io.outputs import RunDestinationError
    from getup.io.records import ConfigError
    from getup.io.runs import RunFormatError
    from getup.io.sims import read_montecarlo, read_simulation
    from getup.sim.setup import setup_simulation

    t0 = time.perf_counter()
    options = table.options()
    try:
        setup = setup_simulation(folder, **options)
        result = setup.simulate()
        for line in setup.lines(result):
            print(line, flush=True)
        code = setup.exit_code(result)
    except (ConfigError, RunFormatError, RunDestinationError) as exc:
        print(f"getup sweep: simulate: error: {exc}", flush=True)
        code = 2
    except KeyboardInterrupt:
        code = 130
    out: dict[str, Any] = {"exit_code": code}
    label = options["controller"]
    try:
        if options.get("samples"):
            r = read_montecarlo(folder / "sim" / f"mc-{label}")
            out.update(success_rate=r["success_rate"], ci95=r["ci95"], n=r["n"])
        else:
            s, _ = read_simulation(folder / "sim" / label)
            out.update(success=s["success"], fall=s["fall"], max_error=s["max_error"])
    except RunFormatError:
        out["error"] = f"no simulation written (exit {code})"
    return {"simulation": out, "simulate_s": time.perf_counter() - t0}


def _solve(item: dict[str, Any], folder: Path, extra: list[str]) -> int:
    """Solve an item as ``getup solve`` does (:func:`getup.solve.setup.setup_solve` on the
    item's task, strategy, overrides and body, the run folder replaced as with ``--force``),
    printing what the command prints; its exit code: 0 solved, 1 not, 2 bad input, 130
    interrupted."""
    from getup.io.outputs import RUN, RunDestinationError, check_output
    from getup.io.records import ConfigError
    from getup.io.runs import RunFormatError
    from getup.solve.setup import result_line, setup_solve, stage_line

    forces, contacts, stages = item["strategy"].split(":", 2)
    try:
        check_output(folder, RUN, force=True)  # before the solve, as the command checks it
        setup = setup_solve(item["task"], forces=forces, contacts=contacts, stages=stages,
                            overrides=[*item["set"], *extra], model=item.get("model") or None)
        for line in [*setup.notes, *setup.header()]:
            print(line, flush=True)
        outcome = setup.solve(on_stage=lambda i, s: print(stage_line(i, s), flush=True))
        outcome.write(folder, force=True)
    except (ConfigError, RunFormatError, RunDestinationError) as exc:
        print(f"getup sweep: error: {exc}", flush=True)
        return 2
    except KeyboardInterrupt:
        return 130
    print(result_line(outcome, folder), flush=True)
    return 130 if outcome.interrupted else (0 if outcome.success else 1)


def run(request: dict[str, Any]) -> int:
    """Solve (and check) one item; returns the solve's exit code, or 3 without a pose.

    Parameters
    ----------
    request : dict
        item (an :meth:`Item.record`), folder (absolute run folder), check, report (bool),
        facts (path of the JSON written at the end).
    """
    item, folder = request["item"], Path(request["folder"])
    facts: dict[str, Any] = {}
    extra: list[str] = []
    if item.get("poses"):
        t0 = time.perf_counter()
        try:
            extra = _poses(item)
            facts["poses"] = extra
        except (RuntimeError, ValueError) as exc:
            print(f"getup sweep: no equilibrium pose for this body and law: {exc}")
            facts.update(exit_code=3, pose_error=str(exc))
        facts["poses_s"] = time.perf_counter() - t0
        Path(request["facts"]).write_text(json.dumps(facts))  # kept if the solve is killed
    code = 3
    if "pose_error" not in facts:
        args = solve_args(item, folder, extra)  # the command that does the same, for the log
        print(f"$ {shlex.join([sys.executable, '-m', 'getup', *args])}", flush=True)
        code = _solve(item, folder, extra)
        sys.stdout.flush()
        facts["exit_code"] = code
        if request.get("check") and code in (0, 1):
            facts.update(_check(folder, bool(request.get("report"))))
        if item.get("simulate") and code == 0:
            facts.update(_simulate(folder, Simulate(**dict(item["simulate"]))))
    Path(request["facts"]).write_text(json.dumps(facts))
    sys.stdout.flush()
    sys.stderr.flush()
    return code


if __name__ == "__main__":
    sys.exit(run(json.loads(Path(sys.argv[1]).read_text())))
