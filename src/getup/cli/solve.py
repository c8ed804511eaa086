"""Sub-commands ``getup solve``, ``getup tasks``, ``getup check`` and ``getup poses``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from getup import io, solve
from getup.cli.errors import UsageError, usage_text
from getup.cli.values import given

MODEL_HELP = ("body model: a TOML file with the fields of src/getup/data/model.toml (Table I, "
              "h0, the sole, g); default that file")


def _progress_printer(status):
    """A runner progress callback that shows IPOPT's latest iteration on a live status line."""

    def progress(index, stage, it, obj, pr, du):
        status.update(f"stage {index + 1} {stage.name}: iter {it:4d}  objective {obj:11.4e}  "
                      f"inf_pr {pr:8.2e}  inf_du {du:8.2e}")
    return progress


def run_solve(task_arg: str, *, forces: str = "A", contacts: str = "F+C",
              stages: str | None = None, overrides: list[str] | None = None,
              out: str | None = None, force: bool = False,
              quiet: bool = False, model_path: str | None = None,
              margins: str | None = None, warm_start: str | None = None) -> int:
    """Solve a task and write its run folder; returns the exit code (0, 1 or 130).

    The destination is checked before the solve (:func:`getup.io.outputs.check_output`);
    with ``force`` an existing run folder's own files and getup's views of it are replaced
    and every other entry is kept, as a line on stderr says.
    If it cannot be written once the solve is done (it changed meanwhile), the run goes to
    a new ``<name>-unsaved-*`` folder beside it, the message says where, and the code is 1.

    ``model_path`` is a model TOML of the user's (default: the shipped Table I model).
    ``margins`` is a margin set (:mod:`getup.io.margins`, shipped name or TOML path); its
    ``N``, when not 0, replaces the task's N (a ``--N`` / ``--set N`` still wins), and its
    ``stages``, when set, is the plan unless ``stages`` is given (default: 4S-FM).
    ``warm_start`` is a run folder: only the plan's final stage is solved, started primal and
    dual from it (:mod:`getup.solve.warm`).

    Parameters
    ----------
    task_arg : str
        A shipped task's name or a task ``.toml`` path.
    forces : {'A', 'E'}
        The force scheme (:func:`getup.solve.plan.load_strategy`).
    contacts : {'F+C', 'F', 'auto'}
        The contact model.
    stages : str, optional
        Stage plan name or ``.toml`` path; None: the margin set's, else getup's default plan.
    overrides : list of str, optional
        ``--set KEY=VALUE`` overrides (task, ``model.*`` and ``contact.*`` keys).
    out : str, optional
        The run folder; None: ``runs/<task>-<forces>-<contacts>-<plan>``, '+' left out.
    force : bool
        Replace an existing run folder.
    quiet : bool
        No progress display on stderr.
    model_path : str, optional
        A model TOML; None: the shipped Table I model.
    margins : str, optional
        A margin set, shipped name or TOML path; None: the paper's problem.
    warm_start : str, optional
        A run folder to re-plan from.

    Raises
    ------
    ConfigError, UsageError
        Bad input (exit code 2); nothing is written.
    """
    from rich.console import Console

    if out:  # a destination holding an input is refused before the inputs are read
        _check_destination(out, force, solve.input_files(task_arg, stages, model_path, margins,
                                                         warm_start))
    setup = solve.setup_solve(task_arg, forces=forces, contacts=contacts, stages=stages,
                              overrides=overrides or [], model=model_path, margins=margins,
                              warm_start=warm_start)
    folder = Path(out) if out else setup.default_out()
    for note in setup.notes:
        print(note, flush=True)
    _say_replaced(folder, _check_destination(folder, force, setup.inputs))
    for line in solve.pose_warnings(setup, task_arg, model_path, overrides or []):
        print(f"getup: warning: {line}", file=sys.stderr)
    console = Console(stderr=True, quiet=quiet)
    for line in setup.header():
        print(line, flush=True)
    with console.status("building the problem ...") as status:
        outcome = setup.solve(progress=_progress_printer(status),
                              on_stage=lambda i, s: print(solve.stage_line(i, s), flush=True))
    if not _write(folder, outcome, force):
        return 130 if outcome.interrupted else 1
    print(solve.result_line(outcome, folder))
    if outcome.interrupted:
        return 130
    return 0 if outcome.success else 1


def _check_destination(folder: str | Path, force: bool, inputs) -> Path:
    """:func:`getup.io.outputs.check_output` of a run folder, said as ``--out``'s refusal."""
    try:
        return io.check_output(folder, io.RUN, force=force, inputs=inputs)
    except io.RunDestinationError as exc:
        raise UsageError(f"--out: {exc.say('--force')}") from None


def _write(folder: Path, outcome, force: bool) -> bool:
    """Write the run into ``folder``; False (and a line on stderr) when the destination
    changed during the solve and the run went to a new folder beside it."""
    try:
        outcome.write(folder, force=force)
    except (OSError, io.RunDestinationError) as exc:
        spare = _save_elsewhere(folder, outcome)
        why = exc.say("--force") if isinstance(exc, io.RunDestinationError) else exc
        print(f"getup: error: {folder} could not be written after the solve ({why}); the run "
              f"is saved in {spare}", file=sys.stderr)
        return False
    return True


def _say_replaced(folder: Path, target: Path) -> None:
    """One line on stderr when ``--force`` is about to replace an existing run folder."""
    if not target.is_dir() or not any(target.iterdir()):
        return
    own, kept = io.replaced_entries(target)
    print(f"getup: --force: {folder} will be replaced ({', '.join(own) or 'nothing'})"
          + (f"; kept: {', '.join(kept)}" if kept else ""), file=sys.stderr)


def _save_elsewhere(folder: Path, outcome) -> Path:
    """Write a finished run into a new folder beside ``folder`` (or in the current one)."""
    import tempfile

    for where in (folder.parent, Path.cwd()):
        try:
            spare = Path(tempfile.mkdtemp(prefix=f"{folder.name}-unsaved-", dir=where))
            return outcome.write(spare, force=True)
        except (OSError, io.RunDestinationError):
            continue
    raise UsageError(f"{folder}: the run could not be written anywhere")


def cmd_solve(args: argparse.Namespace) -> int:
    """``getup solve TASK ...``: :func:`run_solve` with --N and --T as overrides."""
    overrides = list(args.set or [])
    given = {}  # the keys set by a flag of their own, not by --set
    for key in ("N", "T"):
        if getattr(args, key) is not None:
            overrides.append(f"{key}={getattr(args, key)}")
            given[key] = f"--{key}"
    try:
        return run_solve(args.task, forces=args.forces, contacts=args.contacts,
                         stages=args.stages, overrides=overrides, out=args.out,
                         force=args.force, quiet=args.quiet, model_path=args.model,
                         margins=args.margins, warm_start=args.warm_start)
    except io.ConfigError as exc:
        raise UsageError(usage_text(exc, given)) from None


def cmd_tasks(args: argparse.Namespace) -> int:
    """``getup tasks``: the shipped tasks, a line each, and the shipped stage plans."""
    for name in io.task_names():
        task = io.load_task(name)
        print(f"{name}  {task.description:22s} T={task.T:g} s  N={task.N}  "
              f"F={set(task.active_contacts)}  {io.data_path('tasks', name + '.toml')}")
    print("stage plans:")
    for name in solve.plan_names():
        text = " ".join(solve.load_plan(name).description.split()).removeprefix("Ours: ")
        first = text.split(". ")[0].rstrip(".")
        print(f"  {name:6s} {first if len(first) <= 84 else first[:81] + '...'}")
    return 0


def cmd_check(args: argparse.Namespace) -> int:
    """``getup check RUN``: re-derive every row of a run folder; 0 all pass, 1 one fails."""
    from getup.check import check_run

    try:
        run = io.read_run(args.run)
        results = check_run(run)
    except io.RunFormatError as exc:
        raise UsageError(str(exc)) from None
    print(f"getup check {run.path}: task {run.summary['task']}, N={run.N}, "
          f"recomputed independently (Pinocchio dynamics, the contact law in NumPy)")
    for r in results:
        print("  " + r.line())
    failed = [r.name for r in results if not r.ok]
    print(f"{len(failed)} check(s) failed: {', '.join(failed)}" if failed else "all checks pass")
    return 0 if not failed else 1


def cmd_poses(args: argparse.Namespace) -> int:
    """Print the equilibrium poses; with ``--write``, rewrite them into the task files.

    The files are written only once every task's poses are computed, each to the file
    :func:`getup.io.task.load_task` read (a shipped task or the user's .toml path).
    """
    from getup import model as body

    split = solve.split_overrides(args.set or [])
    if split.task:
        raise UsageError(f"--set {split.task[0].split('=')[0].strip()}: getup poses takes "
                         f"model.* and contact.* keys only")
    model = solve.apply_model(body.load_model(args.model, field="model"), split.model)
    cp = solve.apply_contact(body.load_contact("nominal"), split.contact)
    paths = {name: io.task_path(name) for name in args.tasks or io.task_names()}
    shipped = [name for name, path in paths.items() if io.is_shipped_task(path)]
    if args.write and (args.model or args.set) and shipped:
        raise UsageError(f"--write with --model or --set would rewrite the shipped task "
                         f"{shipped[0]} with another body's or law's poses: copy it to a .toml "
                         f"of yours, change its `name`, and give that file's path")
    writes = []
    for name, path in paths.items():
        task = io.load_task(path)
        try:
            start, goal = solve.task_poses(model, cp, task)
        except RuntimeError as exc:
            print(f"{name}: {exc}", file=sys.stderr)
            return 1
        for label, q in (("start", start), ("goal", goal)):
            print(f"{name} {label:5s} {solve.pose_line(model, cp, task.active_contacts, q)}")
        writes.append((path, start, goal))
    if args.write:
        for path, start, goal in writes:
            io.write_poses(path, start, goal)
            print(f"wrote the start and goal poses into {path}")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add solve, tasks, check and poses to the ``getup`` parser."""
    keys = ", ".join(io.override_keys())
    p = sub.add_parser(
        "solve", help="plan a motion and write its run folder",
        description="Plan a motion for TASK (a shipped task name or a .toml path) and write "
                    "its run folder (docs/conventions.md). Exit 0 solved, 1 solver failure "
                    "(or the run saved elsewhere, as the message says), 2 bad input, 130 "
                    "interrupted.",
        epilog=f"--set accepts the task keys: {keys}; the body's: {', '.join(solve.model_keys())} "
               f"(the fields of data/model.toml, list-valued ones as lists of five); and the "
               f"contact law's: {', '.join(solve.contact_keys())}. contact.kappa, contact.f0 and "
               f"contact.xdot_hat change the final stage's law (the paper's problem) and every "
               f"stage using the same contact set, not the relaxed law of a pseudo-static "
               f"stage; contact.mu changes every stage's law. The task's poses stay those of "
               f"its file (a warning says when they do not balance the changed body or law; "
               f"getup sweep recomputes them). Values are TOML values, e.g. "
               f"--set weights.qd=0.2 --set 'bounds.u_max=[300, 500, 500, 200, 150]' "
               f"--set 'model.m=[6.32, 22, 36.8, 3.96, 3.26]' --set contact.mu=0.8.")
    p.add_argument("task", help=f"task name ({', '.join(io.task_names())}) or path to a task .toml")
    p.add_argument("--forces", choices=solve.FORCES, default="A",
                   help="E: contact forces inside Q; A: forces as variables (default A)")
    p.add_argument("--contacts", choices=solve.CONTACTS, default="F+C",
                   help="F: all five contacts; F+C: the task's set F, others y >= 0 (default "
                        "F+C); auto: F+C with F picked from the supports of a cheap "
                        "all-contacts stage (recorded in summary.json)")
    p.add_argument("--stages", type=given,
                   help=f"stage plan: {', '.join(solve.plan_names())} or a .toml path "
                        f"(default {solve.DEFAULT_PLAN}, or the plan a --margins set names; the "
                        f"paper's is 2S)")
    p.add_argument("--N", type=int, help="intervals of the final stage (task default 100)")
    p.add_argument("--T", type=float, help="time horizon, s (task default 5)")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override a task, body (model.*) or contact-law (contact.*) key")
    p.add_argument("--out", type=given,
                   help="run folder (default runs/TASK-FORCES-CONTACTS-STAGES)")
    p.add_argument("--force", action="store_true",
                   help="replace an existing run folder getup wrote: its own files, figures, "
                        "animation and report (other files in it are kept; refused while its "
                        "sim/ holds simulations)")
    p.add_argument("--quiet", action="store_true", help="no live progress")
    p.add_argument("--model", type=given, metavar="TOML", help=MODEL_HELP)
    p.add_argument("--margins", type=given, metavar="NAME",
                   help="execution margins: a shipped margin set (robust) or a .toml path; "
                        "default none (the paper's problem)")
    p.add_argument("--warm-start", type=given, metavar="RUN",
                   help="solve only the plan's final stage, started primal and dual from the "
                        "run folder RUN of a nearby problem (same start pose and contact set; "
                        "another N or T is interpolated in time)")
    p.set_defaults(handler=cmd_solve)

    p = sub.add_parser("tasks", help="list the shipped tasks and stage plans")
    p.set_defaults(handler=cmd_tasks)

    p = sub.add_parser("check", help="re-check a run folder against the equations")
    p.add_argument("run", help="run folder")
    p.set_defaults(handler=cmd_check)

    p = sub.add_parser("poses", help="compute the tasks' static-equilibrium poses")
    p.add_argument("tasks", nargs="*",
                   help="task names or paths to task .toml files (default all shipped tasks)")
    p.add_argument("--write", action="store_true", help="write the poses into the task files")
    p.add_argument("--model", type=given, metavar="TOML", help=MODEL_HELP)
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="a body field (model.*) or a field of the nominal contact law "
                        "(contact.*) changed, as getup solve --set takes it (repeatable)")
    p.set_defaults(handler=cmd_poses)
