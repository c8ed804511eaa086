"""Where getup may write: one check of every destination, and the mark of getup's own outputs.

Every command that writes (solve, plot, animate, report, simulate, bench, sweep) names the
kind of output it writes (:data:`RUN`, :data:`FIGURES`, :data:`REPORT` ...) and calls
:func:`check_output` before any work. The rule is the same for every kind:

- a destination that does not exist, or an empty folder, is written;
- an existing one is replaced only with ``force``, and only if it is an output of the same
  kind that getup wrote: a folder by the format file it holds (``summary.json`` of format
  ``getup.run/1`` ...), a file by :data:`MARK`, which every report, animation and figure
  getup writes carries (an HTML ``generator`` meta tag, a GIF comment, MP4 metadata, PNG
  and SVG metadata), or as a view at its default name in a run folder (:func:`ours`);
- a folder holding something getup did not write (a user's ``notes.txt``) is not replaced;
  a run folder keeps such entries across ``force`` (:func:`replaced_entries`), and a run
  whose ``sim/`` holds simulations is not replaced at all (they belong to its plan);
- a file output has its kind's suffix, so no output can take the name of a run's input
  (``summary.json``, ``trajectory.npz`` ...), and no folder output can be the current
  folder, one of its parents, or a folder holding one of the command's inputs.

A sweep folder is resumed, never replaced (:data:`SWEEP`). Names read from files (a
task's, a sweep spec's) are checked with :func:`getup.io.limits.check_name` where they
become a path. This module uses the standard library only: the run-folder writer
(:mod:`getup.io.runs`) and so ``getup check`` import it.
"""

from __future__ import annotations

import fnmatch
import json
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

MARK = "made by getup"
"""The mark of a file getup wrote: found in its first or last :data:`MARK_SPAN` bytes."""
MARK_SPAN = 1 << 16
HTML_MARK = f'<meta name="generator" content="{MARK}">'
"""The mark in an HTML page's head."""
FIGURE_NAMES = ("frames", "angles", "torques", "contacts")
"""The figures of ``getup plot`` (``RUN/figures``), in the order they are written."""
FIGURE_FORMATS = ("png", "svg")
FIGURE_FILES = tuple(f"{name}.{ext}" for name in FIGURE_NAMES for ext in FIGURE_FORMATS)
"""The files of a figures folder."""
JOURNAL = "journal.jsonl"
"""A sweep's (and a bench's) journal: one finished row a line (:mod:`getup.sweep.journal`)."""
RUN_INPUTS = ("summary.json", "trajectory.npz", "warmstart.npz", "multipliers.npz",
              "ipopt-stage*.log")
"""A run folder's own files: what later commands read, what ``force`` replaces."""


class RunDestinationError(ValueError):
    """A place where an output (a run folder or another) cannot, or may not, be written.

    ``template`` may name the overwrite switch as ``{force}``: ``str()`` says it as the
    library's argument (``force=True``), :meth:`say` in another front end's words.
    """

    def __init__(self, template: str) -> None:
        super().__init__(template)
        self.template = template

    def say(self, force: str) -> str:
        """The message with the overwrite switch called ``force`` (e.g. ``--force``)."""
        return self.template.replace("{force}", force)

    def __str__(self) -> str:
        return self.say("force=True")


@dataclass(frozen=True)
class Kind:
    """A kind of output getup writes.

    Attributes
    ----------
    name : str
        What it is called in messages ("run folder", "report" ...).
    suffixes : tuple of str
        A file's allowed suffixes; () for a folder.
    formats : tuple of (str, str)
        A folder's (file, format) pairs, one of which shows it is of this kind.
    own : tuple of str
        Patterns (fnmatch) of the entries a folder of this kind holds; anything else in it
        is someone else's.
    resume : bool
        An existing folder of this kind is taken up again (a sweep), not replaced.
    """

    name: str
    suffixes: tuple[str, ...] = ()
    formats: tuple[tuple[str, str], ...] = ()
    own: tuple[str, ...] = ()
    resume: bool = False

    @property
    def folder(self) -> bool:
        """A folder output (else a file)."""
        return not self.suffixes

    @property
    def a(self) -> str:
        """The name with its article ("a run folder", "an MP4 animation")."""
        first = self.name.split()[0]
        return f"{'an' if first[0] in 'aeiou' or first in ('MP4', 'HTML') else 'a'} {self.name}"


VIEWS = ("figures", "animation.gif", "animation.mp4", "animation.html", "report.html")
RUN = Kind("run folder", formats=(("summary.json", "getup.run/1"),),
           own=(*RUN_INPUTS, *VIEWS, "sim"))
FIGURES = Kind("figures folder", own=FIGURE_FILES)
SIMULATION = Kind("simulation", formats=(("summary.json", "getup.sim/1"),),
                  own=("summary.json", "simulation.npz", "model.xml", "figures",
                       "animation.*"))
MONTECARLO = Kind("Monte Carlo", formats=(("results.json", "getup.mc/1"),),
                  own=("results.json", "samples", "figures"))
BENCH = Kind("bench folder", formats=(("results.json", "getup.bench/1"), ("cells", "")),
             own=("results.json", "results.json.tmp", "table.csv", "table.md", "cells",
                  JOURNAL))
SWEEP = Kind("sweep folder", formats=((JOURNAL, ""), ("sweep.json", "getup.sweep/1")),
             resume=True)
REPORT = Kind("report", suffixes=(".html", ".htm"))
IMAGE = Kind("image", suffixes=(".png", ".svg", ".pdf"))


def animation(fmt: str) -> Kind:
    """The kind of an animation file of format ``fmt`` ('gif', 'mp4' or 'html')."""
    return Kind(f"{fmt.upper()} animation", suffixes=(".html", ".htm") if fmt == "html" else
                (f".{fmt}",))


def marked(path: Path) -> bool:
    """Whether the file ``path`` carries :data:`MARK` (a file getup wrote)."""
    mark = MARK.encode()
    try:
        with path.open("rb") as fh:
            head = fh.read(MARK_SPAN)
            fh.seek(max(0, path.stat().st_size - MARK_SPAN))
            return mark in head or mark in fh.read()
    except OSError:
        return False


MAGIC = {".gif": (0, b"GIF8"), ".mp4": (4, b"ftyp"), ".html": (0, b"<!DOCTYPE html>")}
"""The first bytes of a view's format, at their offset."""


def ours(path: Path) -> bool:
    """Whether the file ``path`` is getup's: it carries :data:`MARK`, or it is a view at its
    default name in a run folder (``animation.gif`` ...) in that format (getup before 0.2.0
    wrote no mark)."""
    if marked(path):
        return True
    if path.name not in VIEWS or not (path.parent / "summary.json").is_file():
        return False
    offset, magic = MAGIC.get(path.suffix, (0, b"\0"))
    try:
        with path.open("rb") as fh:
            return fh.read(offset + len(magic))[offset:] == magic
    except OSError:
        return False


def is_kind(path: Path, kind: Kind) -> bool:
    """Whether the existing folder ``path`` is an output of ``kind`` (by its format files;
    a figures folder by its file names)."""
    if not kind.formats:
        return path.is_dir() and all(_own(p, kind) for p in path.iterdir())
    for name, fmt in kind.formats:
        entry = path / name
        if not fmt and entry.exists():
            return True
        if fmt and entry.is_file():
            try:
                if json.loads(entry.read_text()).get("format") == fmt:
                    return True
            except (OSError, ValueError, AttributeError):
                continue
    return False


def _own(entry: Path, kind: Kind) -> bool:
    """Whether an entry of a folder of ``kind`` is getup's own."""
    if not any(fnmatch.fnmatchcase(entry.name, p) for p in kind.own):
        return False
    if kind is RUN and entry.name in VIEWS:  # a view of the run: getup's if marked
        return is_kind(entry, FIGURES) if entry.name == "figures" else ours(entry)
    return True


def foreign(path: Path, kind: Kind) -> list[str]:
    """The entries of the folder ``path`` (of ``kind``) that getup did not write, sorted."""
    return sorted(p.name for p in path.iterdir() if not _own(p, kind))


def replaced_entries(path: Path) -> tuple[list[str], list[str]]:
    """What replacing the run folder ``path`` does: (entries replaced, entries kept).

    The run's own files and getup's views of it (figures, animation, report) are replaced;
    every other entry (a user's files and folders) is kept, moved into the new folder.
    """
    own, kept = [], []
    for p in sorted(path.iterdir()):
        (own if _own(p, RUN) else kept).append(p.name)
    return own, kept


def _sims(path: Path) -> list[str]:
    """The simulations and Monte Carlos in ``RUN/sim`` (any entry counts)."""
    sim = path / "sim"
    return sorted(p.name for p in sim.iterdir()) if sim.is_dir() else []


def _either(words: tuple[str, ...]) -> str:
    """``.png, .svg or .pdf``."""
    return " or ".join([", ".join(words[:-1]), words[-1]] if len(words) > 1 else words)


def _listed(names: list[str], k: int = 3) -> str:
    return ", ".join(names[:k]) + (f" and {len(names) - k} more" if len(names) > k else "")


def _check_existing(path: str | Path, target: Path, kind: Kind, force: bool) -> None:
    """The rule of the module docstring for an existing ``target``."""
    if not kind.folder:
        if target.is_dir():
            raise RunDestinationError(f"{path}: is a folder, not {kind.a} file")
        if not force:
            raise RunDestinationError(f"{path} exists (use {{force}} to replace it)")
        if not ours(target):
            raise RunDestinationError(f"{path}: exists and is not {kind.a} getup wrote; "
                                      f"{{force}} replaces only those")
        return
    if not target.is_dir():
        raise RunDestinationError(f"{path}: exists and is not a folder")
    if not any(target.iterdir()):
        return
    if not is_kind(target, kind):
        what = f" (no {' or '.join(n for n, _ in kind.formats)})" if kind.formats else ""
        raise RunDestinationError(f"{path}: exists and is not {kind.a}{what}; give a new "
                                  f"or empty folder")
    if kind.resume:
        if is_kind(target, BENCH):  # a bench journals its cells too: not a sweep to resume
            raise RunDestinationError(f"{path}: is a bench folder, not {kind.a}; give a "
                                      f"new or empty folder")
        return
    if not force:
        raise RunDestinationError(f"{path} exists (use {{force}} to replace it)")
    if kind is RUN:
        sims = _sims(target)
        if sims:
            raise RunDestinationError(
                f"{path}: its sim/ holds simulations of the plan {{force}} would replace "
                f"({_listed(sims)}); move or delete {Path(path) / 'sim'}, or give another "
                f"folder")
        return
    others = foreign(target, kind)
    if others:
        raise RunDestinationError(f"{path}: holds {_listed(others)}, which getup did not "
                                  f"write; move it away or give another folder")


def check_output(path: str | Path, kind: Kind, *, force: bool = False,
                 inputs: tuple[str | Path, ...] = ()) -> Path:
    """Refuse a destination of ``kind`` before any work is done (the module's rule).

    Parameters
    ----------
    path : str or Path
        The destination as given; ``..`` and symbolic links are resolved first, so the
        checks are about what would really be replaced. Missing parents are created when
        the output is written.
    kind : Kind
        What is written there.
    force : bool
        An existing output of ``kind`` that getup wrote may be replaced.
    inputs : tuple of str or Path
        Files the command reads; none may lie inside a folder output or be a file output.

    Returns
    -------
    Path
        The resolved destination.

    Raises
    ------
    RunDestinationError
        Naming the destination and what is wrong with it (``{force}`` for the switch).
    """
    target, here = Path(os.path.realpath(path)), Path.cwd().resolve()
    if kind.folder and (target == here or target in here.parents):
        raise RunDestinationError(f"{path}: is the current directory or one of its parents "
                                  f"(give a folder of its own)")
    if not kind.folder and target.suffix.lower() not in kind.suffixes:
        raise RunDestinationError(f"{path}: {kind.a} is written to a "
                                  f"{_either(kind.suffixes)} file")
    if kind in (RUN, BENCH, SWEEP) and is_kind(target.parent, RUN) and any(
            fnmatch.fnmatchcase(target.name, p) for p in RUN.own):
        raise RunDestinationError(f"{path}: {target.name} is the name of a run folder's own "
                                  f"entry, not a place for {kind.a}")
    for item in inputs:
        real = Path(os.path.realpath(item))
        if real == target or target in real.parents:
            raise RunDestinationError(f"{path}: holds {item}, an input of this command; it "
                                      f"would be replaced")
    if target.exists():
        _check_existing(path, target, kind, force)
    ancestor = target.parent
    while not ancestor.exists():
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise RunDestinationError(f"{path}: {ancestor} is a file, not a folder")
    try:  # the real test: a folder can be made there (os.access says yes to root anywhere)
        os.rmdir(tempfile.mkdtemp(prefix=".getup-probe.", dir=ancestor))
    except OSError as exc:
        raise RunDestinationError(f"{path}: cannot write in {ancestor} ({exc.strerror})") from None
    return target


def write_file(path: Path, write) -> Path:
    """Write a file through a temporary sibling renamed at the end (``write(tmp)``), so
    that a failure leaves the previous file, or none, never half of one."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        write(Path(tmp))
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, path)
    finally:
        Path(tmp).unlink(missing_ok=True)
    return path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
