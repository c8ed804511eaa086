"""Just-in-time compilation of CasADi Functions to C, with an on-disk cache.

:func:`compiled` generates C code for a Function, compiles it with the system C compiler
into a shared library named by the SHA-256 of the source and the compile command, and
loads it back with :func:`casadi.external`. A second call with the same Function (in this
or any later process) finds the library in the cache and does not compile. The cache
directory is ``~/.cache/getup/jit``, or ``$GETUP_CACHE_DIR`` when that is set.

The compiled Function evaluates the same floating-point operations as the SX virtual
machine (same results to the bit, measured), but it has no derivatives: differentiate
before compiling, or compile the reverse derivative along (``reverse=True``). Nothing
here falls back to the uncompiled Function; the caller decides what a
:class:`RuntimeError` means.
"""

from __future__ import annotations

import hashlib
import logging
import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import casadi as ca

FLAGS = ("-O1",)
"""Optimisation flags. Measured on the stage functions of T2 (scheme A, gcc 12): -O2 and
-O3 evaluate within 5 % of -O1 but take 1.5 times as long to compile (Hessian: 0.63 s at
-O1, 0.96 s at -O2); -O0 evaluates half as fast."""

COMPILERS = ("cc", "gcc")
"""C compilers looked up on PATH, first found wins."""

log = logging.getLogger(__name__)


def cache_dir() -> Path:
    """The cache directory (created): ``$GETUP_CACHE_DIR`` or ``~/.cache/getup/jit``.

    Raises
    ------
    RuntimeError
        If it cannot be created.
    """
    env = os.environ.get("GETUP_CACHE_DIR")
    path = Path(env).expanduser() if env else Path.home() / ".cache" / "getup" / "jit"
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RuntimeError(f"jit: cannot create the cache directory {path}: {exc}") from exc
    return path


def find_compiler() -> str | None:
    """Path of the first C compiler of :data:`COMPILERS` on PATH, or None."""
    for name in COMPILERS:
        path = shutil.which(name)
        if path is not None:
            return path
    return None


def c_source(fun: ca.Function, reverse: bool = False) -> str:
    """Self-contained C source of ``fun`` (no header), exporting the symbol ``fun.name()``.

    Parameters
    ----------
    fun : casadi.Function
    reverse : bool
        Also export ``fun.reverse(1)`` as ``adj1_<name>``, the symbol that
        :func:`casadi.external` looks up for a reverse-mode derivative.

    Returns
    -------
    str
        The C source.
    """
    gen = ca.CodeGenerator(f"{fun.name()}.c", {"with_header": False})
    gen.add(fun)
    if reverse:
        gen.add(fun.reverse(1))
    return gen.dump()


def _compile(cc: str, source: str, target: Path, flags: tuple[str, ...]) -> None:
    """Compile ``source`` into the shared library ``target``, atomically.

    The library is written under a temporary name in the target's directory and then
    renamed, so a concurrent process sees either no file or a complete one.

    Raises
    ------
    RuntimeError
        If the compiler fails (the message carries its output), cannot be run, or the
        directory cannot be written.
    """
    folder = target.parent
    c_path = so_tmp = None
    try:
        fd, c_path = tempfile.mkstemp(suffix=".c", prefix=f".{target.stem}-", dir=folder)
        with os.fdopen(fd, "w") as fh:
            fh.write(source)
        fd, so_tmp = tempfile.mkstemp(suffix=".so", prefix=f".{target.stem}-", dir=folder)
        os.close(fd)
        cmd = [cc, *flags, "-shared", "-fPIC", "-o", so_tmp, c_path, "-lm"]
        proc = subprocess.run(cmd, capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            raise RuntimeError(f"jit: {' '.join(cmd)} failed with exit code {proc.returncode}:"
                               f"\n{proc.stderr.strip()}")
        os.replace(so_tmp, target)
    except OSError as exc:
        raise RuntimeError(f"jit: cannot build {target}: {exc}") from exc
    finally:
        for path in (c_path, so_tmp):
            if path is not None and os.path.exists(path):
                os.unlink(path)


def compiled(fun: ca.Function, reverse: bool = False,
             flags: tuple[str, ...] = FLAGS) -> ca.Function:
    """A compiled equivalent of ``fun``, from the on-disk cache or freshly built.

    Parameters
    ----------
    fun : casadi.Function
        Any Function that CasADi can generate C code for (SX, or MX without callbacks).
    reverse : bool
        Compile its first-order reverse derivative ``fun.reverse(1)`` too, so that
        reverse-mode AD (gradients) through the compiled Function works.
    flags : tuple of str
        Compiler flags besides ``-shared -fPIC``; part of the cache key.

    Returns
    -------
    casadi.Function
        An external Function with the name, inputs, outputs and sparsity of ``fun``. It
        has no derivatives but, with ``reverse``, the first-order reverse one.

    Raises
    ------
    RuntimeError
        If no C compiler is on PATH, the cache directory cannot be written or the
        compilation fails.
    """
    cc = find_compiler()
    if cc is None:
        raise RuntimeError(f"jit: no C compiler on PATH (looked for {', '.join(COMPILERS)})")
    source = c_source(fun, reverse)
    command = " ".join([Path(cc).name, *flags])
    key = hashlib.sha256(f"{command}\n{source}".encode()).hexdigest()
    target = cache_dir() / f"{key}.so"
    if target.exists():
        log.debug("jit: %s cache hit %s", fun.name(), target)
        _mark_used(target)
    else:
        t0 = time.perf_counter()
        _compile(cc, source, target, flags)
        log.info("jit: compiled %s (%d kB of C) in %.2f s -> %s", fun.name(),
                 len(source) // 1024, time.perf_counter() - t0, target)
    return ca.external(fun.name(), str(target))


CACHE_ENTRY = re.compile(r"^[0-9a-f]{64}\.so$")
"""Names of the libraries :func:`compiled` writes (the SHA-256 key); nothing else in the
cache directory is ever listed or removed."""


def _mark_used(target: Path) -> None:
    """Set the library's modification time to now, so that age means time since last use."""
    try:
        os.utime(target)
    except OSError:
        pass  # a read-only cache still works; pruning by age is then by build time


def cache_entries() -> list[Path]:
    """The compiled libraries in :func:`cache_dir`, oldest use first."""
    files = [p for p in cache_dir().iterdir() if CACHE_ENTRY.match(p.name) and p.is_file()]
    return sorted(files, key=lambda p: p.stat().st_mtime)


def prune_cache(older_than_days: float | None = None) -> tuple[int, int]:
    """Remove the compiled libraries of :func:`cache_dir` unused for over ``older_than_days``.

    Parameters
    ----------
    older_than_days : float or None
        Age since last use, days, beyond which a library is removed; None removes all.

    Returns
    -------
    files : int
        Number of libraries removed.
    nbytes : int
        Their total size, bytes.
    """
    cutoff = None if older_than_days is None else time.time() - older_than_days * 86400.0
    files = nbytes = 0
    for path in cache_entries():
        st = path.stat()
        if cutoff is not None and st.st_mtime >= cutoff:
            continue
        path.unlink(missing_ok=True)
        files, nbytes = files + 1, nbytes + st.st_size
    return files, nbytes
