"""A portfolio: several stage plans at once, one process each, or one after the other.

A plan file with ``portfolio = ["4S-FM", "2S"]`` (and no stages) runs each listed plan in
a forked child process (the two cores of the machine, one plan each). With ``rule =
"first"`` (the default) the first plan to succeed wins and the others are stopped (SIGTERM
to the children this process started); with ``rule = "best"`` every plan runs to its end
and the lowest objective among the successful ones wins. The run folder is the winner's,
with ``strategy.stages`` the portfolio's name and ``strategy.portfolio`` = {``plans``,
``rule``, ``winner``, ``results``: one entry a plan, {``plan``, ``status``: the final
stage's IPOPT status, or ``stopped``, ``iterations``, ``wall_s``, ``objective``}}. A
Ctrl-C reaches every plan (one process group): they stop at the end of their IPOPT
iteration, and the best of what they return within :data:`GRACE_S` is the run (a SIGINT
sent to this process alone is passed on to the plans after :data:`FORWARD_S`).

With ``rule = "fallback"`` (:func:`run_in_turn`) the plans run one after the other in this
process, each only if every plan before it failed: the first success wins, and a plan not
reached has the status ``not run``. The summary's ``iterations`` and ``wall_s`` are then
those of every plan that ran (the failed attempts cost their time too), while ``stages``
are the winner's.
"""

from __future__ import annotations

import signal
import time
from multiprocessing.connection import wait

from getup import procs
from getup.io.task import Task
from getup.model.params import ModelParams
from getup.solve.plan import StagePlan, Strategy, load_plan


def _result(name: str, summary: dict, wall_s: float) -> dict:
    """One member's entry of ``summary["strategy"]["portfolio"]["results"]``."""
    return {"plan": name, "status": summary["stages"][-1]["status"],
            "success": summary["success"], "iterations": summary["iterations"],
            "wall_s": wall_s, "objective": summary["stages"][-1]["objective"]}


def _record(summary: dict, plan: StagePlan, members: list[Strategy], winner: str,
            results: dict) -> None:
    """Put the portfolio (its plans, rule, winner and every member's entry) in the winner's
    ``summary["strategy"]``, named after the portfolio plan."""
    summary["strategy"] = {
        **summary["strategy"], "stages": plan.name, "on_failure": plan.on_failure,
        "portfolio": {"plans": [m.plan.name for m in members], "rule": plan.rule,
                      "winner": winner, "results": [results[m.plan.name] for m in members]}}


def _child(conn, solve, task: Task, strategy: Strategy, model: ModelParams) -> None:
    try:
        out = solve(task, strategy, model)
        conn.send(("ok", out))
    except BaseException as exc:
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
    finally:
        conn.close()


def run_portfolio(task: Task, strategy: Strategy, model: ModelParams, solve, on_stage=None):
    """Run the plans of ``strategy.plan.portfolio`` at once; return the winner's outcome.

    The steps: one forked child a plan (:func:`_start`), the race (:func:`_race`), the
    winner (:func:`_pick`) and its summary (:func:`_record`).

    Parameters
    ----------
    task, model
    strategy : Strategy
        Its plan lists the member plans (names or paths) in ``portfolio``.
    solve : callable
        ``solve(task, strategy, model) -> RunOutcome`` for one member (the runner's).
    on_stage : callable, optional
        Called with (stage_index, stage summary) for the winner's stages, at the end.

    Returns
    -------
    RunOutcome
        The winner's, its summary amended (see module docstring). If no plan succeeds, the
        one whose final stage got furthest (lowest objective) is returned, unsuccessful.
    """
    plan = strategy.plan
    t0 = time.perf_counter()
    members = [Strategy(strategy.forces, strategy.contacts, load_plan(p)) for p in plan.portfolio]
    conns = _start(members, solve, task, model)
    children = [proc for _, proc, _ in conns.values()]
    results: dict[str, dict] = {}
    outcomes: dict = {}
    try:
        interrupted = _race(conns, plan.rule, t0, outcomes, results)
    finally:
        for p in children:
            if p.is_alive():
                p.terminate()
                p.join()
    for m in members:
        results.setdefault(m.plan.name, {"plan": m.plan.name, "status": "stopped",
                                         "success": False})
    if interrupted and not outcomes:
        raise KeyboardInterrupt
    winner = _pick(outcomes, results, plan.rule)
    if winner is None:
        raise RuntimeError("portfolio: no plan returned a result: "
                           + "; ".join(f"{k}: {v['status']}" for k, v in results.items()))
    out = outcomes[winner]
    s = out.summary
    _record(s, plan, members, winner, results)
    s["wall_s"] = time.perf_counter() - t0
    if on_stage is not None:
        for i, stage in enumerate(s["stages"]):
            on_stage(i, stage)
    return out


def _start(members: list[Strategy], solve, task: Task, model: ModelParams) -> dict:
    """One forked child a member plan (:func:`getup.procs.fork_context`), each answering on
    a pipe of its own.

    Returns
    -------
    dict
        The read end of each child's pipe: (member, process, start time).
    """
    ctx = procs.fork_context()
    conns = {}
    for member in members:
        parent, child = ctx.Pipe(duplex=False)
        proc = ctx.Process(target=_child, args=(child, solve, task, member, model), daemon=True)
        proc.start()
        child.close()
        conns[parent] = (member, proc, time.perf_counter())
    return conns


def _race(conns: dict, rule: str, t0: float, outcomes: dict, results: dict) -> bool:
    """Collect the children's results into ``outcomes`` and ``results`` until every child
    has answered, or (rule ``first``) one has succeeded (the others then stopped and
    ``stopped``), or the grace period after a Ctrl-C is over.

    A Ctrl-C reaches the children through the terminal's process group; one that reached
    this process alone is passed on (SIGINT) to the children that have not answered within
    :data:`FORWARD_S`, and the race waits :data:`GRACE_S` more for them.

    Returns
    -------
    bool
        Whether a Ctrl-C (KeyboardInterrupt) came.
    """
    interrupted = forwarded = False
    while conns:
        timeout = None if not interrupted else GRACE_S if forwarded else FORWARD_S
        try:
            ready = wait(list(conns), timeout=timeout)
        except KeyboardInterrupt:  # the children stop at the end of their iteration
            interrupted = True
            continue
        if not ready and not forwarded:  # a SIGINT to this process alone: pass it on
            for _, p, _ in conns.values():
                procs.send(p.pid, signal.SIGINT)
            forwarded = True
            continue
        if not ready:
            break  # the grace period after a Ctrl-C is over
        for conn in ready:
            member, proc, _ = conns.pop(conn)
            _collect(conn, proc, member.plan.name, t0, outcomes, results)
            name = member.plan.name
            if rule == "first" and results[name]["success"]:
                for other, p, _ in list(conns.values()):
                    p.terminate()
                    p.join()
                    results[other.plan.name] = {"plan": other.plan.name,
                                                "status": "stopped", "success": False}
                conns.clear()
                break
    return interrupted


GRACE_S = 10.0
"""s: how long a Ctrl-C waits for the plans to stop at the end of their iteration."""

FORWARD_S = 1.0
"""s: after a Ctrl-C, plans that have not answered within this time are sent SIGINT (the
signal reached this process alone, as ``kill -INT`` or ``timeout -s INT`` send it)."""


def _collect(conn, proc, name: str, t0: float, outcomes: dict, results: dict) -> None:
    """Receive one plan's result into ``outcomes`` and ``results``."""
    try:
        kind, payload = conn.recv()
    except EOFError:
        kind, payload = "error", "the process ended without a result"
    proc.join()
    if kind == "ok":
        outcomes[name] = payload
        results[name] = _result(name, payload.summary, time.perf_counter() - t0)
    else:
        results[name] = {"plan": name, "status": f"error: {payload}", "success": False}


def _pick(outcomes: dict, results: dict, rule: str) -> str | None:
    ok = [k for k in outcomes if results[k]["success"]]
    if ok:
        if rule == "first":
            return min(ok, key=lambda k: results[k]["wall_s"])
        return min(ok, key=lambda k: results[k]["objective"])
    if outcomes:
        return min(outcomes, key=lambda k: results[k]["objective"])
    return None


def run_in_turn(task: Task, strategy: Strategy, model: ModelParams, solve, on_stage=None):
    """Run the plans of ``strategy.plan.portfolio`` one after the other until one succeeds.

    Parameters
    ----------
    task, model
    strategy : Strategy
        Its plan lists the member plans (names or paths) in ``portfolio``, the first being
        the one tried first.
    solve : callable
        ``solve(task, strategy, model, on_stage=...) -> RunOutcome`` for one member (the
        runner's).
    on_stage : callable, optional
        Called with (stage_index, stage summary) after each stage of every plan that runs,
        as it ends, the stage's name prefixed with its plan's (``2S/dynamic``).

    Returns
    -------
    RunOutcome
        The first successful plan's, its summary amended as :func:`run_portfolio` does, with
        ``iterations`` and ``wall_s`` over every plan that ran. If none succeeds, the first
        plan's (unsuccessful). A Ctrl-C (an interrupted outcome) ends the turn with that
        outcome; a KeyboardInterrupt before a later plan has solved a stage returns the first
        plan's, ``summary["interrupted"]`` saying so.
    """
    plan = strategy.plan
    t0 = time.perf_counter()
    members = [Strategy(strategy.forces, strategy.contacts, load_plan(p)) for p in plan.portfolio]
    results: dict[str, dict] = {}
    outcomes: dict = {}
    winner = stopped = None
    for member in members:
        name = member.plan.name
        t1 = time.perf_counter()
        try:
            out = solve(task, member, model, on_stage=_named(on_stage, name))
        except KeyboardInterrupt:
            if not outcomes:
                raise
            stopped = f"before plan {name} had solved a stage"
            break
        outcomes[name] = out
        results[name] = _result(name, out.summary, time.perf_counter() - t1)
        if out.summary["success"] or out.interrupted:
            winner = name
            break
    for m in members:
        results.setdefault(m.plan.name, {"plan": m.plan.name, "status": "not run",
                                         "success": False})
    winner = winner or members[0].plan.name
    out = outcomes[winner]
    s = out.summary
    if stopped:
        s["interrupted"] = stopped
    _record(s, plan, members, winner, results)
    s["iterations"] = sum(r.get("iterations", 0) for r in results.values())
    s["wall_s"] = time.perf_counter() - t0
    return out


def _named(on_stage, plan: str):
    """``on_stage`` with the stage's name prefixed by its plan's; None for None."""
    if on_stage is None:
        return None
    return lambda i, stage: on_stage(i, {**stage, "name": f"{plan}/{stage['name']}"})
