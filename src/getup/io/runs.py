"""The run folder: ``trajectory.npz``, ``summary.json`` and ``warmstart.npz`` (docs/conventions.md).

Writers go through :func:`write_run` (atomic: a temporary sibling folder renamed at the
end); every reader (check, plots, animation, report, simulate, a warm start, bench) goes
through :func:`read_run` (or :func:`as_run`, which takes a folder or a :class:`Run`), which
refuses unknown formats, wrong shapes, non-finite arrays, a time axis that does not
increase, a truncated file and summary entries out of range (:mod:`getup.io.run_fields`)
with a :class:`RunFormatError`.
"""

from __future__ import annotations

import json
import numbers
import os
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from getup.io.names import NLINK
from getup.io.outputs import RUN, check_output, replaced_entries
from getup.io.outputs import RunDestinationError as RunDestinationError  # the API names it here
from getup.io.run_fields import (
    RunFormatError,
    SummaryError,
    check_multipliers,
    check_summary,
    check_times,
    load_npz,
    read_json,
)

FORMAT = "getup.run/1"

TRAJECTORY_KEYS = ("t", "q", "qd", "u", "P", "fc", "foot")
WARMSTART_KEYS = ("t", "q", "qd", "u", "P")
SUMMARY_KEYS = ("format", "task", "q_start", "q_goal", "T", "N", "strategy", "active_contacts",
                "contact", "model", "weights", "stages", "success", "iterations", "wall_s",
                "provenance")




def expected_shapes(N: int) -> dict[str, tuple[int, ...]]:
    """Shapes of the ``trajectory.npz`` arrays for ``N`` intervals (docs/conventions.md)."""
    return {"t": (N + 1,), "q": (N + 1, NLINK), "qd": (N + 1, NLINK), "u": (N, NLINK),
            "P": (N + 1, NLINK + 1, 2), "fc": (N, NLINK, 2), "foot": (N, 3)}


@dataclass(frozen=True)
class Run:
    """A run folder read into memory.

    Attributes
    ----------
    path : Path
        The run folder.
    summary : dict
        ``summary.json`` as parsed.
    traj : dict of str to ndarray
        ``trajectory.npz``: t (N+1,), q and qd (N+1, 5), u (N, 5), P (N+1, 6, 2),
        fc (N, 5, 2), foot (N, 3); SI units.
    warm : dict of str to ndarray or None
        ``warmstart.npz`` (t, q, qd, u, P) for two-stage runs, else None.
    multipliers : dict of str to ndarray or None
        ``multipliers.npz`` (the final stage's multipliers, :mod:`getup.solve.warm`), None
        without that file.
    """

    path: Path
    summary: dict[str, Any]
    traj: dict[str, np.ndarray]
    warm: dict[str, np.ndarray] | None
    multipliers: dict[str, np.ndarray] | None = None

    @property
    def N(self) -> int:
        """Number of intervals."""
        return int(self.summary["N"])


def _check_arrays(name: str, arrays: dict[str, np.ndarray], keys: tuple[str, ...], N: int,
                  T: float | None = None) -> None:
    shapes = expected_shapes(N)
    for key in keys:
        if key not in arrays:
            raise RunFormatError(f"{name}: array {key!r} is missing")
        arr = arrays[key]
        if not isinstance(arr, np.ndarray) or arr.dtype.kind not in "iuf":
            raise RunFormatError(f"{name}: array {key!r} is not an array of numbers")
        if arr.shape != shapes[key]:
            raise RunFormatError(f"{name}: array {key!r} has shape {arr.shape}, "
                                 f"expected {shapes[key]} for N = {N}")
        if not np.all(np.isfinite(arr)):
            raise RunFormatError(f"{name}: array {key!r} holds non-finite values")
    check_times(f"{name}: t", arrays["t"], T)


def _load_npz(path: Path, keys: tuple[str, ...], N: int, T: float) -> dict[str, np.ndarray]:
    arrays = load_npz(path)
    _check_arrays(str(path), arrays, keys, N, T)
    return arrays


def read_run(path: str | Path) -> Run:
    """Read and validate a run folder.

    Parameters
    ----------
    path : str or Path
        The run folder.

    Returns
    -------
    Run
        Its summary and arrays (shapes and SI units as in :class:`Run`).

    Raises
    ------
    RunFormatError
        Missing folder or file, unreadable or truncated JSON/NPZ, unknown ``format``,
        missing keys, summary entries out of range (:func:`getup.io.run_fields.check_summary`),
        arrays whose shapes do not match ``N`` or that hold non-finite values, a time axis
        that does not run from 0 to T strictly increasing, or a ``multipliers.npz`` a warm
        start could not use.
    """
    if not isinstance(path, str | os.PathLike):
        raise RunFormatError(f"{path!r}: not a run folder (give its path, or a Run)")
    path = Path(path)
    if not path.is_dir():
        why = "a file, not a folder" if path.exists() else "no such directory"
        raise RunFormatError(f"{path}: not a run folder ({why})")
    spath = path / "summary.json"
    if not spath.exists():
        raise RunFormatError(f"{path}: not a run folder (no summary.json)")
    summary = read_json(spath)
    if not isinstance(summary, dict):
        raise RunFormatError(f"{spath}: expected a JSON object")
    fmt = summary.get("format")
    if fmt != FORMAT:
        raise RunFormatError(f"{spath}: unknown run format {fmt!r} (this getup reads {FORMAT!r})")
    N = _checked_summary(summary, spath)
    T = float(summary["T"])
    traj = _load_npz(path / "trajectory.npz", TRAJECTORY_KEYS, N, T)
    wpath = path / "warmstart.npz"
    warm = _load_npz(wpath, WARMSTART_KEYS, N, T) if wpath.exists() else None
    mpath = path / "multipliers.npz"
    mult = None
    if mpath.exists():
        mult = load_npz(mpath, numeric=False)
        check_multipliers(str(mpath), mult, N)
    return Run(path=path, summary=summary, traj=traj, warm=warm, multipliers=mult)


def as_run(run: Run | str | Path) -> Run:
    """A run folder read (a path) or a :class:`Run` checked as :func:`read_run` checks one.

    Parameters
    ----------
    run : Run, str or Path
        A run folder's path, or a run already in memory (perhaps changed since it was read).

    Raises
    ------
    RunFormatError
        What :func:`read_run` refuses, of the folder or of the run's contents.
    """
    if not isinstance(run, Run):
        return read_run(run)
    if not isinstance(run.summary, dict):
        raise RunFormatError(f"{run.path}: summary: expected a dict, got {run.summary!r}")
    if run.summary.get("format", FORMAT) != FORMAT:
        raise RunFormatError(f"{run.path}: unknown run format {run.summary['format']!r}")
    N = _checked_summary(run.summary, f"{run.path}/summary.json")
    T = float(run.summary["T"])
    _check_arrays("trajectory", run.traj, TRAJECTORY_KEYS, N, T)
    if run.warm is not None:
        _check_arrays("warmstart", run.warm, WARMSTART_KEYS, N, T)
    if run.multipliers is not None:
        check_multipliers("multipliers", run.multipliers, N)
    return run


def _checked_summary(summary: dict, where: str | Path) -> int:
    """N of a summary that has every key of :data:`SUMMARY_KEYS` and a positive integer N;
    RunFormatError (said of ``where``) otherwise. Shared by :func:`read_run` and
    :func:`write_run`, so that a run written is a run read."""
    missing = [k for k in SUMMARY_KEYS if k not in summary]
    if missing:
        raise RunFormatError(f"{where}: missing keys {', '.join(missing)}")
    N = summary["N"]
    if isinstance(N, bool) or not isinstance(N, numbers.Integral) or N < 1:
        raise RunFormatError(f"{where}: N must be a positive integer, got {N!r}")
    try:
        check_summary(summary)
    except SummaryError as exc:  # said of the file where it is
        raise SummaryError(str(exc).replace("summary.json", str(where), 1)) from None
    return int(N)


OWN_FILES = ("summary.json", "trajectory.npz", "warmstart.npz")
"""The run folder's own files, which ``texts`` and ``arrays`` of :func:`write_run` may not
name."""


def _as_arrays(what: str, data: dict, keys: tuple[str, ...]) -> dict[str, np.ndarray]:
    """The ``keys`` of ``data`` as float arrays (those present; :func:`_check_arrays` names
    a missing one); RunFormatError for a non-numeric one."""
    out = {}
    for k in (k for k in keys if k in data):
        try:
            out[k] = np.asarray(data[k], dtype=float)
        except (TypeError, ValueError) as exc:
            raise RunFormatError(f"{what} {k}: not numeric ({exc})") from None
    return out


def write_run(path: str | Path, summary: dict[str, Any], traj: dict[str, np.ndarray],
              warm: dict[str, np.ndarray] | None = None, *, force: bool = False,
              texts: dict[str, str] | None = None,
              arrays: dict[str, dict[str, np.ndarray]] | None = None) -> Path:
    """Write a run folder atomically.

    The files go to a temporary sibling folder that is renamed to ``path`` at the end, so
    a reader never sees a half-written run.

    Parameters
    ----------
    path : str or Path
        The run folder; its parent is created if needed.
    summary : dict
        ``summary.json``: every key of :data:`SUMMARY_KEYS` (``format`` defaults to
        :data:`FORMAT`); NumPy values and paths are converted to JSON.
    traj : dict of str to array_like
        ``trajectory.npz``, SI units, N = ``summary["N"]``: t (N+1,) s, q (N+1, 5) rad,
        qd (N+1, 5) rad/s, u (N, 5) N m, P (N+1, 6, 2) m, fc (N, 5, 2) N,
        foot (N, 3) [ft0 N, fn0 N, u_1/fn0 m]. Only these keys are written.
    warm : dict of str to array_like, optional
        ``warmstart.npz`` (two-stage runs): t, q, qd, u, P of the same shapes and units;
        only these keys are written.
    force : bool
        Replace an existing run folder ``path`` that getup wrote: its own files and getup's
        views of it (figures, animation, report) go, every other entry (a user's) is kept
        (:func:`getup.io.outputs.check_output`, :func:`getup.io.outputs.replaced_entries`).
    texts : dict of str to str, optional
        Further files, name to text contents (e.g. IPOPT logs).
    arrays : dict of str to dict, optional
        Further ``.npz`` files, name to arrays (e.g. ``multipliers.npz``, beyond the
        run-folder format of docs/conventions.md).

    Returns
    -------
    Path
        The run folder written: ``path`` with ``..`` and symbolic links resolved.

    Raises
    ------
    RunDestinationError
        ``path`` exists and ``force`` is false, or it is not a place for a run folder.
    RunFormatError
        The summary misses a key, or the arrays do not have the run folder's shapes or hold
        non-finite values (nothing is written).
    """
    for name, value, optional in (("summary", summary, False), ("traj", traj, False),
                                  ("warm", warm, True)):
        if not (isinstance(value, dict) or (optional and value is None)):
            raise RunFormatError(f"{name}: expected a dict, got {type(value).__name__}")
    path = Path(path)
    if summary.get("format", FORMAT) != FORMAT:
        raise RunFormatError(f"summary format {summary['format']!r}: only {FORMAT} is written")
    summary = {**summary, "format": FORMAT}
    N = _checked_summary(json.loads(json.dumps(summary, default=json_default)), "summary")
    for name in [*(texts or {}), *(arrays or {})]:
        if Path(name).name != name or name in ("", ".", "..") or name in OWN_FILES:
            raise RunFormatError(f"{name!r}: not a file name of its own in a run folder")
    traj = _as_arrays("trajectory", traj, TRAJECTORY_KEYS)
    T = float(summary["T"])
    _check_arrays("trajectory", traj, TRAJECTORY_KEYS, N, T)
    if warm is not None:
        warm = _as_arrays("warmstart", warm, WARMSTART_KEYS)
        _check_arrays("warmstart", warm, WARMSTART_KEYS, N, T)
    path = check_output(path, RUN, force=force)
    keep = replaced_entries(path)[1] if path.is_dir() else []

    def fill(tmp: Path) -> None:
        np.savez(tmp / "trajectory.npz", **{k: traj[k] for k in TRAJECTORY_KEYS})
        if warm is not None:
            np.savez(tmp / "warmstart.npz", **warm)
        for name, text in (texts or {}).items():
            (tmp / name).write_text(text)
        for name, data in (arrays or {}).items():
            np.savez(tmp / name, **data)
        (tmp / "summary.json").write_text(json.dumps(summary, indent=2, default=json_default))

    return write_folder(path, fill, keep)


def write_folder(path: Path, fill: Callable[[Path], None], keep: list[str] | None = None) -> Path:
    """Fill a new folder and rename it to ``path``, so a reader never sees it half-written.

    Parameters
    ----------
    path : Path
        The folder; an existing one is replaced (put back if the rename fails), its parent
        created if needed.
    fill : callable
        ``fill(tmp)`` writes the files into the empty temporary folder ``tmp`` (a sibling of
        ``path``, with the umask's permissions).
    keep : list of str, optional
        Entries of the existing ``path`` moved into the new folder (put back on failure);
        ``fill`` must not write these names.

    Returns
    -------
    Path
        ``path``.
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    holder = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    tmp = holder / "new"
    try:
        tmp.mkdir()  # mode 0o777 less the umask (mkdtemp's own folder is 0o700)
        fill(tmp)
        if path.exists():
            moved = _carry(path, tmp, keep or [])
            old = holder / "old"
            try:
                os.replace(path, old)
            except OSError:
                _carry(tmp, path, moved)
                raise
            try:
                os.replace(tmp, path)
            except OSError:
                os.replace(old, path)  # put the previous folder back, then report
                _carry(tmp, path, moved)
                raise
        else:
            os.replace(tmp, path)
    finally:
        shutil.rmtree(holder, ignore_errors=True)
    return path


def _carry(src: Path, dst: Path, names: list[str]) -> list[str]:
    """Move the entries ``names`` of ``src`` into ``dst`` (same file system); the names
    moved. One that cannot be moved puts the others back and raises."""
    moved: list[str] = []
    try:
        for name in names:
            if (dst / name).exists():
                raise OSError(f"{dst / name} exists")
            os.rename(src / name, dst / name)
            moved.append(name)
    except OSError:
        for name in moved:
            os.rename(dst / name, src / name)
        raise
    return moved


def json_default(obj: Any) -> Any:
    """JSON of NumPy arrays and scalars and of paths (``json.dumps(default=...)``)."""
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"cannot serialise {type(obj).__name__}")
