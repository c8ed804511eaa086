"""Sub-commands ``getup plot``, ``getup animate`` and ``getup report`` (read run folders only).

A missing, corrupted or unknown-format run folder is a usage error: one line on stderr
and exit code 2 (via :class:`getup.cli.UsageError`), no traceback.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from .cli import UsageError
from .runio import Run, RunFormatError, read_run

ANIMATION_FORMATS = ("gif", "mp4", "html")


def _read(path: str) -> Run:
    """:func:`read_run`, with every unreadable folder turned into a :class:`UsageError`."""
    try:
        return read_run(path)
    except RunFormatError as exc:
        raise UsageError(str(exc)) from None


def cmd_plot(args: argparse.Namespace) -> int:
    """``getup plot RUN [--out DIR] [--strip FILE]``: PNG + SVG figures; prints the paths."""
    from .plots import write_figures, write_frame_strip

    run = _read(args.run)
    out = Path(args.out) if args.out else run.path / "figures"
    paths = write_figures(run, out)
    if args.strip:
        paths.append(write_frame_strip(run, args.strip))
    for path in paths:
        print(path)
    return 0


def cmd_animate(args: argparse.Namespace) -> int:
    """``getup animate RUN [--format F] [--fps n] [--out FILE]``; prints the path."""
    from .animate import write_animation

    if args.fps is not None and not args.fps > 0:
        raise UsageError(f"--fps must be positive, got {args.fps:g}")
    run = _read(args.run)
    out = Path(args.out) if args.out else run.path / f"animation.{args.format}"
    try:
        path = write_animation(run, out, fmt=args.format, fps=args.fps)
    except (RuntimeError, OSError) as exc:
        raise UsageError(f"could not write {out}: {exc}") from None
    print(path)
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    """``getup report RUN [RUN ...] [--out FILE]``; prints the path of the HTML file."""
    from .report import write_report

    runs = [_read(p) for p in args.runs]
    if args.out:
        out = Path(args.out)
    else:
        out = runs[0].path / "report.html" if len(runs) == 1 else Path("report.html")
    path = write_report(runs, out)
    print(path)
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``plot``, ``animate`` and ``report`` to the ``getup`` command line."""
    p = subparsers.add_parser(
        "plot", help="write the figures of a run (PNG and SVG)",
        description="Write the frame strip, joint angles, torques and contact forces of a "
                    "run folder as PNG and SVG.")
    p.add_argument("run", metavar="RUN", help="run folder")
    p.add_argument("--out", metavar="DIR", help="output folder (default: RUN/figures)")
    p.add_argument("--strip", metavar="FILE",
                   help="also write the frame strip alone to FILE (e.g. docs/T1_frames.png)")
    p.set_defaults(handler=cmd_plot)

    p = subparsers.add_parser(
        "animate", help="write the motion of a run as GIF, MP4 or HTML",
        description="Animate a run folder in real time (N+1 frames lasting T unless --fps).")
    p.add_argument("run", metavar="RUN", help="run folder")
    p.add_argument("--format", choices=ANIMATION_FORMATS, default="gif",
                   help="file format (default: gif)")
    p.add_argument("--fps", type=float, default=None,
                   help="frames per second (default: one frame per node, lasting T)")
    p.add_argument("--out", metavar="FILE", help="output file (default: RUN/animation.<ext>)")
    p.set_defaults(handler=cmd_animate)

    p = subparsers.add_parser(
        "report", help="write a self-contained HTML report of one or more runs",
        description="Write one HTML file (figures, animation, tables inlined; no network "
                    "needed) for one or more run folders.")
    p.add_argument("runs", metavar="RUN", nargs="+", help="run folder(s)")
    p.add_argument("--out", metavar="FILE",
                   help="output file (default: RUN/report.html for one run, ./report.html "
                        "for several)")
    p.set_defaults(handler=cmd_report)
