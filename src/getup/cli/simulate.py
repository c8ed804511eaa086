"""Sub-command ``getup simulate``: play a run's plan on the simulated plant, or a Monte Carlo.

Exit codes: 0 the simulation succeeded (every sample, for a Monte Carlo), 1 it or a sample
failed (the folder is written all the same), 2 bad input (one line, nothing written), 130
Ctrl-C (a Monte Carlo keeps the samples done).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from getup.cli.errors import UsageError
from getup.io.runs import RunFormatError, read_run
from getup.io.sims import check_label
from getup.sim import DT, DT_RANGE, KICK_MAX

CONTACTS = ("nominal", "sharp")


def _check(args: argparse.Namespace) -> None:
    """Refuse bad flag values with one line (before anything is compiled or written)."""
    from getup.sim.controllers import KINDS

    lo, hi = DT_RANGE
    if args.controller not in KINDS:
        raise UsageError(f"--controller: {args.controller!r} is not one of {', '.join(KINDS)}")
    if not lo <= args.dt <= hi:
        raise UsageError(f"--dt: {args.dt:g} s is outside the allowed range [{lo:g}, {hi:g}]")
    if args.samples is not None and args.samples < 1:
        raise UsageError(f"--samples: {args.samples} must be at least 1")
    if not args.kick >= 0:
        raise UsageError(f"--kick: {args.kick:g} rad/s must be a number >= 0")
    if args.seed < 0:
        raise UsageError(f"--seed: {args.seed} must be an integer >= 0")
    if args.jobs < 1:
        raise UsageError(f"--jobs: {args.jobs} must be at least 1")
    check_label(args.label)
    try:
        read_run(args.run)
    except RunFormatError as exc:
        raise UsageError(str(exc)) from None


def cmd_simulate(args: argparse.Namespace) -> int:
    """``getup simulate RUN ...``: one simulation, or ``--samples`` of them; prints a line."""
    _check(args)
    label = args.label or args.controller
    if args.samples:
        from getup.sim.montecarlo import run_montecarlo

        r = run_montecarlo(args.run, args.controller, n=args.samples, seed=args.seed,
                           kick=args.kick, label=args.label, dt=args.dt, jobs=args.jobs,
                           contact=args.contact)
        rec = r["success_rate_recoverable"]
        print(f"{r['done']}/{r['n']} samples, success {r['success_rate']:.3f} (95 % CI "
              f"{r['ci95'][0]:.3f}-{r['ci95'][1]:.3f}); recoverable kicks {r['recoverable']}: "
              f"{'—' if rec is None else f'{rec:.3f}'}; {r['wall_s']:.1f} s "
              f"-> {Path(args.run) / 'sim' / f'mc-{label}'}")
        if args.figures:
            from getup.viz.simulation import montecarlo_figures

            for path in montecarlo_figures(Path(args.run) / "sim" / f"mc-{label}"):
                print(path)
        if r["interrupted"]:
            return 130
        return 0 if r["success_rate"] == 1 else 1
    from getup.sim.simulate import simulate

    s = simulate(args.run, args.controller, dt=args.dt, contact=args.contact, label=args.label)
    fall = s["fall"]
    what = "no fall" if fall is None else f"fall ({fall['kind']}) at {fall['t']:.3f} s"
    div = s["divergence_t"]
    verdict = "success" if s["success"] else "FAILED"
    if s["failed_rules"]:
        verdict += f" ({'; '.join(s['failed_rules'])})"
    print(f"{s['controller']['kind']}: {verdict}, {what}, "
          f"max error {s['max_error']:.4f} rad, error > 0.1 rad "
          f"{'never' if div is None else f'from {div:.3f} s'}, {s['wall_s']:.2f} s "
          f"-> {Path(args.run) / 'sim' / label}")
    if args.figures:
        from getup.viz.simulation import simulation_figures

        for path in simulation_figures(Path(args.run) / "sim" / label):
            print(path)
    return 0 if s["success"] else 1


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``getup simulate`` to the top-level sub-parsers."""
    p = sub.add_parser(
        "simulate", help="play a run's plan on a simulated plant (and Monte Carlo)",
        description="Play the plan of run folder RUN on the simulated plant (the same body, "
                    "all five contact points live, a fixed-step Radau IIA integrator) under a "
                    "controller, and write RUN/sim/<label>/ (docs/conventions.md); with "
                    "--samples, a Monte Carlo of perturbed plants written to "
                    "RUN/sim/mc-<label>/results.json. Exit 0 success, 1 a fall or a failed "
                    "sample, 2 bad input, 130 interrupted.")
    p.add_argument("run", metavar="RUN", help="run folder")
    p.add_argument("--controller", default="qp",
                   help="open (the planned torques), tvlqr, or qp (LQR torques kept inside "
                        "the foot's limits by a QP each step; default)")
    p.add_argument("--label", help="folder name under RUN/sim (default: the controller)")
    p.add_argument("--dt", type=float, default=DT,
                   help=f"plant and control step, s, {DT_RANGE[0]:g} to {DT_RANGE[1]:g} "
                        f"(default {DT:g})")
    p.add_argument("--contact", choices=CONTACTS, default="nominal",
                   help="the plant's contact law: the run's, or a sharper one (kappa x4, "
                        "xdot_hat / 2); with --samples, the law each sample perturbs")
    p.add_argument("--samples", type=int, help="Monte Carlo: the number of perturbed samples")
    p.add_argument("--seed", type=int, default=0, help="Monte Carlo seed (default 0)")
    p.add_argument("--kick", type=float, default=0.2,
                   help=f"Monte Carlo: norm of the joint-rate kick, rad/s, 0 to {KICK_MAX:g} "
                        f"(default 0.2)")
    p.add_argument("--jobs", type=int, default=2,
                   help="Monte Carlo: samples simulated at a time (default 2)")
    p.add_argument("--figures", action="store_true", help="also write the figures")
    p.set_defaults(handler=cmd_simulate)
