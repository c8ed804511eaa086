"""Sub-commands ``getup plot``, ``getup animate`` and ``getup report`` (read run folders only).

A missing, corrupted or unknown-format run folder, an ``--fps`` outside
:data:`getup.viz.outputs.FPS_RANGE` and an output that may not or cannot be written are
usage errors: one line on stderr and exit code 2 (via :class:`getup.cli.UsageError`), no
traceback, nothing written. Every destination (:mod:`getup.viz.outputs` picks the default
ones) is checked before any drawing by :func:`getup.io.outputs.check_output`: an existing
one is replaced only with ``--force``, and only if it is getup's own output of the same
kind.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from getup import io, viz
from getup.cli.errors import UsageError
from getup.cli.values import given


def _read(path: str):
    """:func:`getup.read_run`, with every unreadable folder turned into a
    :class:`UsageError`."""
    try:
        return io.read_run(path)
    except io.RunFormatError as exc:
        raise UsageError(str(exc)) from None


def _cannot_write(path: str | Path, exc: Exception, flag: str = "--out") -> UsageError:
    """The one-line error, naming ``flag``, for an output that could not be written."""
    reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else exc
    blocker = next((p for p in Path(path).parents if p.exists() and not p.is_dir()), None)
    if blocker is not None:  # mkdir says "File exists" for a file in the way
        reason = f"{blocker} is a file, not a folder"
    return UsageError(f"{flag}: could not write {path}: {reason}")


def _check_out(path: str | Path, kind, force: bool, flag: str = "--out") -> None:
    """:func:`getup.io.check_output`, its refusal said as a :class:`UsageError` naming
    ``flag``."""
    try:
        io.check_output(path, kind, force=force)
    except io.RunDestinationError as exc:
        raise UsageError(f"{flag}: {exc.say('--force')}") from None


def cmd_plot(args: argparse.Namespace) -> int:
    """``getup plot RUN [--out DIR] [--strip FILE]``: PNG + SVG figures; prints the paths."""
    run = _read(args.run)
    if args.strip:
        viz.check_image_file(args.strip)  # before any figure is written
    out = viz.figures_folder(run, args.out)
    _check_out(out, io.FIGURES, args.force)
    if args.strip:
        _check_out(args.strip, io.IMAGE, args.force, "--strip")
    try:
        paths = viz.write_figures(run, out, force=args.force)
    except OSError as exc:
        raise _cannot_write(out, exc) from None
    if args.strip:
        try:
            paths.append(viz.write_frame_strip(run, args.strip, force=args.force))
        except OSError as exc:
            raise _cannot_write(args.strip, exc, "--strip") from None
    for path in paths:
        print(path)
    return 0


def cmd_animate(args: argparse.Namespace) -> int:
    """``getup animate RUN [--format F] [--fps n] [--out FILE]``; prints the path."""
    viz.check_fps(args.fps)
    run = _read(args.run)
    if args.sim is not None:
        return _animate_simulation(run, args)
    out = viz.animation_file(run.path, args.format, args.out)
    viz.check_format(out, args.format)  # the format's suffix, said as the format's
    _check_out(out, io.animation(args.format), args.force)
    try:
        path = viz.write_animation(run, out, fmt=args.format, fps=args.fps, force=args.force)
    except (RuntimeError, OSError) as exc:
        raise _cannot_write(out, exc) from None
    print(path)
    return 0


def _animate_simulation(run, args: argparse.Namespace) -> int:
    """``getup animate RUN --sim LABEL``: the simulation ``RUN/sim/LABEL`` over its plan."""
    folder = viz.simulation_folder(run, args.sim)
    out = viz.animation_file(folder, args.format, args.out)
    viz.check_format(out, args.format)
    _check_out(out, io.animation(args.format), args.force)
    try:
        path = viz.write_simulation_animation(folder, out, args.format, args.fps or viz.FPS,
                                              force=args.force)
    except io.RunFormatError as exc:
        raise UsageError(str(exc)) from None
    except (RuntimeError, OSError) as exc:
        raise _cannot_write(out, exc) from None
    print(path)
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    """``getup report RUN [RUN ...] [--out FILE]``; prints the path of the HTML file."""
    runs = [_read(p) for p in args.runs]
    out = viz.report_file(runs, args.out)
    _check_out(out, io.REPORT, args.force)
    try:
        path = viz.write_report(runs, out, force=args.force)
    except OSError as exc:
        raise _cannot_write(out, exc) from None
    print(path)
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``plot``, ``animate`` and ``report`` to the ``getup`` command line."""
    p = subparsers.add_parser(
        "plot", help="write the figures of a run (PNG and SVG)",
        description="Write the frame strip, joint angles, torques and contact forces of a "
                    "run folder as PNG and SVG.")
    p.add_argument("run", metavar="RUN", help="run folder")
    p.add_argument("--out", type=given, metavar="DIR", help="output folder (default: RUN/figures)")
    p.add_argument("--strip", type=given, metavar="FILE",
                   help="also write the frame strip alone to FILE, .png, .svg or .pdf (e.g. "
                        "docs/T1_frames.png)")
    p.add_argument("--force", action="store_true",
                   help="replace an existing figures folder (and --strip image) that getup "
                        "wrote (nothing else)")
    p.set_defaults(handler=cmd_plot)

    p = subparsers.add_parser(
        "animate", help="write the motion of a run as GIF, MP4 or HTML",
        description="Animate a run folder in real time (N+1 frames lasting T unless --fps).")
    p.add_argument("run", metavar="RUN", help="run folder")
    p.add_argument("--format", choices=viz.ANIMATION_FORMATS, default="gif",
                   help="file format (default: gif)")
    lo, hi = viz.FPS_RANGE
    p.add_argument("--fps", type=float, default=None,
                   help=f"frames per second, {lo:g} to {hi:g} (default: one frame per node, "
                        f"lasting T)")
    p.add_argument("--out", type=given, metavar="FILE",
                   help="output file, of the format's suffix (default: RUN/animation.<ext>)")
    p.add_argument("--force", action="store_true",
                   help="replace an existing animation that getup wrote (nothing else)")
    p.add_argument("--sim", type=given, metavar="LABEL",
                   help="animate the simulation RUN/sim/LABEL (getup simulate) over its plan, "
                        "drawn as a ghost (default output RUN/sim/LABEL/animation.<ext>, "
                        "25 fps of simulated time)")
    p.set_defaults(handler=cmd_animate)

    p = subparsers.add_parser(
        "report", help="write a self-contained HTML report of one or more runs",
        description="Write one HTML file (figures, animation, tables inlined; no network "
                    "needed) for one or more run folders.")
    p.add_argument("runs", metavar="RUN", nargs="+", help="run folder(s)")
    p.add_argument("--out", type=given, metavar="FILE",
                   help="output .html file (default: RUN/report.html for one run, "
                        "./report.html for several)")
    p.add_argument("--force", action="store_true",
                   help="replace an existing report that getup wrote (nothing else)")
    p.set_defaults(handler=cmd_report)
