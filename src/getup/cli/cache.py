"""Sub-command ``getup cache``: what the JIT cache holds, and pruning it.

The cache (:mod:`getup.ocp.jit`) gets one shared library per compiled stage function and
stage structure (the numbers of a stage, N, T, weights, contact law and body, are inputs of
the generated code), about 50 kB each, and a small recipe file per stage seen; nothing
removes them by itself. ``getup cache`` lists the directory, the number of libraries and
their size; ``--older-than DAYS`` removes those not used for that long, ``--clear`` all.
"""

from __future__ import annotations

import argparse
import sys
import time


def _days(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number of days: {text!r}") from None
    if not value >= 0.0:
        raise argparse.ArgumentTypeError(f"days must be >= 0, got {text}")
    return value


def _size(nbytes: int) -> str:
    return f"{nbytes / 1e6:.1f} MB" if nbytes >= 1e5 else f"{nbytes / 1e3:.0f} kB"


def run_cache(args: argparse.Namespace) -> int:
    """``getup cache [--clear | --older-than DAYS]``; prints one line a fact.

    Exit 0, or 2 (one line on stderr) when the cache directory cannot be created or read.
    """
    try:
        return _report(args)
    except (RuntimeError, OSError) as exc:
        print(f"getup: error: {exc}", file=sys.stderr)
        return 2


def _report(args: argparse.Namespace) -> int:
    from getup.ocp import cache_dir, cache_entries, prune_cache

    if args.clear or args.older_than is not None:
        files, nbytes = prune_cache(None if args.clear else args.older_than)
        print(f"removed {files} compiled libraries ({_size(nbytes)}) from {cache_dir()}")
    entries = cache_entries()
    total = sum(p.stat().st_size for p in entries)
    print(f"JIT cache {cache_dir()}: {len(entries)} compiled libraries, {_size(total)}")
    if entries:
        age = (time.time() - entries[0].stat().st_mtime) / 86400.0
        print(f"least recently used: {age:.1f} days ago")
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    """Add ``getup cache`` to the top-level sub-parsers."""
    p = sub.add_parser(
        "cache", help="show or prune the JIT cache of compiled stage functions",
        description="Show the JIT cache ($GETUP_CACHE_DIR or ~/.cache/getup/jit): its "
                    "compiled libraries and their size. Only files getup wrote (named by "
                    "a SHA-256 key) are counted or removed.")
    group = p.add_mutually_exclusive_group()
    group.add_argument("--clear", action="store_true", help="remove every compiled library")
    group.add_argument("--older-than", type=_days, metavar="DAYS",
                       help="remove the libraries not used for more than DAYS days")
    p.set_defaults(handler=run_cache)
