"""Sub-command ``getup export RUN --mjcf FILE``: a run's body as MuJoCo's XML model.

Exit codes: 0 written, 2 bad input (one line; nothing written, an existing FILE untouched
unless --force).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from getup import io, sim
from getup.cli.errors import UsageError


def cmd_export(args: argparse.Namespace) -> int:
    """``getup export RUN --mjcf FILE [--geometry G] [--force]``; prints the file written."""
    if args.geometry is not None and args.geometry not in sim.GEOMETRIES:
        raise UsageError(f"--geometry: {args.geometry!r} is not one of "
                         f"{', '.join(sim.GEOMETRIES)}")
    out = Path(args.mjcf)
    if out.is_dir():
        raise UsageError(f"--mjcf: {out} is a folder")
    if out.exists() and not args.force:
        raise UsageError(f"--mjcf: {out} exists (use --force to replace it)")
    if not out.parent.is_dir():
        raise UsageError(f"--mjcf: {out.parent} is not a folder")
    try:
        run = io.read_run(args.run)
    except io.RunFormatError as exc:
        raise UsageError(str(exc)) from None
    try:
        xml = sim.mujoco_xml(run.summary, args.geometry)
    except io.ConfigError as exc:
        raise UsageError(f"{args.run}: {exc}") from None
    try:
        sim.write_mjcf(out, xml, force=args.force)
    except (OSError, FileExistsError) as exc:
        raise UsageError(f"--mjcf: {exc}") from None
    print(out)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``getup export`` to the top-level sub-parsers."""
    p = sub.add_parser(
        "export", help="write a run's body as a MuJoCo model (MJCF)",
        description="Write the MJCF of run folder RUN's body, built from its summary.json "
                    "alone, as `getup simulate --engine mujoco` simulates it (docs/mujoco.md). "
                    "Exit 0 written, 2 bad input.")
    p.add_argument("run", metavar="RUN", help="run folder")
    p.add_argument("--mjcf", metavar="FILE", required=True, help="the MJCF file to write")
    p.add_argument("--geometry", default=None,
                   help="contact geometry: points (spheres at the five contact points; "
                        "default) or capsules (each link a capsule)")
    p.add_argument("--force", action="store_true", help="replace an existing FILE")
    p.set_defaults(handler=cmd_export)
