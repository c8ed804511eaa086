"""Sub-command ``getup simulate``: play a run's plan on the simulated plant, or a Monte Carlo.

Exit codes: 0 the simulation succeeded (every sample, for a Monte Carlo), 1 it or a sample
failed (the folder is written all the same), 2 bad input (one line, nothing written), 130
Ctrl-C (a Monte Carlo keeps the samples done).
"""

from __future__ import annotations

import argparse

from getup import io, sim
from getup.cli.errors import UsageError
from getup.sim import DT, DT_RANGE, KICK_MAX

CONTACTS = ("nominal", "sharp")


def _check(args: argparse.Namespace) -> None:
    """Refuse bad flag values with one line (before anything is compiled or written)."""
    lo, hi = DT_RANGE
    if args.controller not in sim.KINDS:
        raise UsageError(f"--controller: {args.controller!r} is not one of "
                         f"{', '.join(sim.KINDS)}")
    if not lo <= args.dt <= hi:
        raise UsageError(f"--dt: {args.dt:g} s is outside the allowed range [{lo:g}, {hi:g}]")
    try:
        if args.samples is not None:
            io.check_count(args.samples, "samples", io.SAMPLES)
        io.check_count(args.jobs, "jobs", io.WORKERS)
    except io.ConfigError as exc:
        raise UsageError(f"--{exc.field}: {exc.message}") from None
    if not args.kick >= 0:
        raise UsageError(f"--kick: {args.kick:g} rad/s must be a number >= 0")
    if args.seed < 0:
        raise UsageError(f"--seed: {args.seed} must be an integer >= 0")
    if args.engine not in sim.ENGINES:
        raise UsageError(f"--engine: {args.engine!r} is not one of {', '.join(sim.ENGINES)}")
    if args.engine != "mujoco" and args.geometry is not None:
        raise UsageError("--geometry: only with --engine mujoco")
    if args.engine == "mujoco" and args.contact != "nominal":
        raise UsageError(f"--contact: {args.contact!r} is getup's law; with --engine mujoco "
                         f"the contact is MuJoCo's own (only 'nominal')")
    for flag, given in (("--noise", args.noise), ("--delay", args.delay),
                        ("--estimator", args.estimator is not None)):
        if given and args.engine != "mujoco":
            raise UsageError(f"{flag}: only with --engine mujoco")
    if args.estimator not in (None, "none", "predict"):
        raise UsageError(f"--estimator: {args.estimator!r} is not one of none, predict")
    if args.delay not in (0, 1):
        raise UsageError(f"--delay: {args.delay} is not 0 or 1 control period")
    if args.geometry is not None and args.geometry not in sim.GEOMETRIES:
        raise UsageError(f"--geometry: {args.geometry!r} is not one of "
                         f"{', '.join(sim.GEOMETRIES)}")


def _setup(args: argparse.Namespace):
    """:func:`getup.sim.setup_simulation` of the flags, its refusals said as the command's:
    a run the reader refuses, a destination naming ``--label``."""
    try:
        return sim.setup_simulation(
            args.run, args.controller, label=args.label, dt=args.dt, contact=args.contact,
            engine=args.engine, geometry=args.geometry, noise=args.noise, delay=args.delay,
            estimator=args.estimator, samples=args.samples, seed=args.seed, kick=args.kick,
            jobs=args.jobs, force=args.force)
    except io.RunFormatError as exc:
        raise UsageError(str(exc)) from None
    except io.RunDestinationError as exc:
        raise UsageError(f"--label: {exc.say('--force')}") from None


def cmd_simulate(args: argparse.Namespace) -> int:
    """``getup simulate RUN ...``: one simulation, or ``--samples`` of them; prints a line."""
    _check(args)
    setup = _setup(args)
    result = setup.simulate()
    for line in setup.lines(result):
        print(line)
    if args.figures:
        from getup import viz

        figures = viz.montecarlo_figures if setup.samples else viz.simulation_figures
        for path in figures(setup.folder):
            print(path)
    return setup.exit_code(result)


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``getup simulate`` to the top-level sub-parsers."""
    p = sub.add_parser(
        "simulate", help="play a run's plan on a simulated plant (and Monte Carlo)",
        description="Play the plan of run folder RUN on the simulated plant (the same body, "
                    "all five contact points live, a fixed-step Radau IIA integrator; or "
                    "MuJoCo's, --engine mujoco) under a controller, and write "
                    "RUN/sim/<label>/ (docs/conventions.md); with "
                    "--samples, a Monte Carlo of perturbed plants written to "
                    "RUN/sim/mc-<label>/results.json. Exit 0 success, 1 a fall or a failed "
                    "sample, 2 bad input, 130 interrupted.")
    p.add_argument("run", metavar="RUN", help="run folder")
    p.add_argument("--controller", default="qp",
                   help="open (the planned torques), tvlqr, qp (LQR torques kept inside "
                        "the foot's limits by a QP each step; default) or robot (encoders "
                        "and the ankle's force sensor, gains free of the contact law, the "
                        "ankle torque limited by the measured load; docs/mujoco.md)")
    p.add_argument("--label", help="folder name under RUN/sim (default: the controller)")
    p.add_argument("--force", action="store_true",
                   help="replace an earlier simulation (or, with --samples, Monte Carlo) of "
                        "this label; never one of the other kind or a folder with files of "
                        "yours")
    p.add_argument("--dt", type=float, default=DT,
                   help=f"plant and control step, s, {DT_RANGE[0]:g} to {DT_RANGE[1]:g} "
                        f"(default {DT:g})")
    p.add_argument("--contact", choices=CONTACTS, default="nominal",
                   help="the plant's contact law: the run's, or a sharper one (kappa x4, "
                        "xdot_hat / 2); with --samples, the law each sample perturbs "
                        "(getup's engine only)")
    p.add_argument("--engine", default="getup",
                   help="the plant: getup (the planner's body on a welded foot, the run's "
                        "contact law; default) or mujoco (the body built from the run's "
                        "summary.json on a free foot; docs/mujoco.md)")
    p.add_argument("--geometry", default=None,
                   help="with --engine mujoco: the contact geometry, points (spheres at "
                        "the five contact points; default) or capsules (each link a "
                        "capsule)")
    p.add_argument("--noise", action="store_true",
                   help="with --engine mujoco: the controller's sensors are noisy (encoders "
                        "1e-4 rad, rates 0.02 rad/s, foot force 2 N; docs/mujoco.md)")
    p.add_argument("--delay", type=int, default=0,
                   help="with --engine mujoco: control periods between a measurement and "
                        "its torque, 0 or 1 (default 0)")
    p.add_argument("--estimator", default=None,
                   help="with --engine mujoco: none (the controller uses its measurements as "
                        "they come; default) or predict (its own model's one-step prediction "
                        "corrected by them, carried over the delay)")
    p.add_argument("--samples", type=int,
                   help=f"Monte Carlo: the number of perturbed samples (1 to {io.SAMPLES:,})")
    p.add_argument("--seed", type=int, default=0, help="Monte Carlo seed (default 0)")
    p.add_argument("--kick", type=float, default=0.2,
                   help=f"Monte Carlo: norm of the joint-rate kick, rad/s, 0 to {KICK_MAX:g} "
                        f"(default 0.2)")
    p.add_argument("--jobs", type=int, default=2,
                   help=f"Monte Carlo: samples simulated at a time, 1 to {io.WORKERS} (default 2)")
    p.add_argument("--figures", action="store_true", help="also write the figures")
    p.set_defaults(handler=cmd_simulate)
