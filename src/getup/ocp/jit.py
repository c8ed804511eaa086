"""Just-in-time compilation of CasADi Functions to C, with an on-disk cache.

:func:`compiled` generates C code for a Function, compiles it with the system C compiler
into a shared library named by the SHA-256 of the source and the compile command, and
loads it back with :func:`casadi.external`. A second call with the same Function (in this
or any later process) finds the library in the cache and does not compile. The cache
directory is ``~/.cache/getup/jit``, or ``$GETUP_CACHE_DIR`` when that is set.

The numbers of the Function (the interval length, weights, contact law and body of a
stage, folded by CasADi into constants of the graph) are lifted out of the C source: each
use of a constant in the generated code reads an entry of one extra input instead, and
the values are passed at run time (:func:`getup.ocp.lift.lift_numbers`). So the library
depends on the graph's structure only, and a stage on another grid, horizon, weight set,
contact law or body finds the library of the first one in the cache; only a value that
changes the graph (CasADi simplifies ``x * 1`` and ``x * 0``) makes another library. A
recipe file (:func:`compiled_recipe`) remembers which library and which numbers a given
stage needs, so that a stage seen before is loaded without generating code at all.

The compiled Function evaluates the same floating-point operations as the SX virtual
machine (same results to the bit, measured, and checked at one random point each time a
library is loaded), but it has no derivatives: differentiate before compiling, or compile
the reverse derivative along (``reverse=True``). Nothing here falls back to the
uncompiled Function; the caller decides what a :class:`RuntimeError` means.
"""

from __future__ import annotations

import functools
import hashlib
import logging
import os
import re
import shutil
import subprocess
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import casadi as ca
import numpy as np

from getup import numerics
from getup.io.records import ConfigError
from getup.ocp.lift import LiftError, c_source, lift_numbers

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
    ConfigError
        ``field="GETUP_CACHE_DIR"``: it cannot be created (a file in its place, no
        permission), said before any work.
    """
    env = os.environ.get("GETUP_CACHE_DIR")
    path = Path(env).expanduser() if env else Path.home() / ".cache" / "getup" / "jit"
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        why = "a file is in its place" if path.exists() else (exc.strerror or str(exc))
        raise ConfigError(f"cannot create the cache directory {path}: {why}",
                          field="GETUP_CACHE_DIR") from None
    return path


def find_compiler() -> str | None:
    """Path of the first C compiler of :data:`COMPILERS` on PATH, or None."""
    for name in COMPILERS:
        path = shutil.which(name)
        if path is not None:
            return path
    return None


class Compiled:
    """A compiled Function with its numbers bound: called and mapped like ``fun``.

    Attributes
    ----------
    external : casadi.Function
        The library's Function: the inputs of ``fun`` and then the numbers (none for a
        Function whose code :func:`getup.ocp.lift.lift_numbers` does not know: then the
        numbers stay in the code).
    numbers : casadi.DM or None
        The values of the numbers input.
    library : str
        Path of the shared library.
    """

    def __init__(self, external: ca.Function, numbers: np.ndarray | None,
                 library: str = "") -> None:
        self.external = external
        self.numbers = None if numbers is None else ca.DM(numbers)
        self.library = library or external.name()

    def name(self) -> str:
        """The compiled Function's name."""
        return self.external.name()

    def _args(self, args) -> list:
        return [*args] if self.numbers is None else [*args, self.numbers]

    def __call__(self, *args):
        return self.external(*self._args(args))

    def call(self, args):
        """Like :meth:`casadi.Function.call` (a list of inputs, a list of outputs)."""
        return self.external.call(self._args(args))

    def n_in(self) -> int:
        """Inputs, without the lifted numbers."""
        return self.external.n_in() - (self.numbers is not None)

    def n_out(self) -> int:
        """Outputs."""
        return self.external.n_out()

    def map(self, n: int) -> ca.Function:
        """``fun.map(n)`` with the numbers passed once, not repeated per column."""
        if self.numbers is None:
            return self.external.map(n)
        k = self.external.n_in() - 1
        mapped = self.external.map(f"map{n}_{self.name()}", "serial", n, [k], [])
        ins = [ca.MX.sym(mapped.name_in(i), mapped.sparsity_in(i)) for i in range(k)]
        return ca.Function(f"{self.name()}_map{n}", ins, mapped.call([*ins, self.numbers]),
                           self.external.name_in()[:k], self.external.name_out())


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
             flags: tuple[str, ...] = FLAGS) -> Compiled | ca.Function:
    """A compiled equivalent of ``fun``, from the on-disk cache or freshly built.

    Parameters
    ----------
    fun : casadi.Function
        An SX Function.
    reverse : bool
        Compile its first-order reverse derivative ``fun.reverse(1)`` too, so that
        reverse-mode AD (gradients) through the compiled Function works.
    flags : tuple of str
        Compiler flags besides ``-shared -fPIC``; part of the cache key.

    Returns
    -------
    Compiled or casadi.Function
        Called and mapped like ``fun`` (same inputs, outputs and sparsity), with its numbers
        bound (:func:`getup.ocp.lift.lift_numbers`); for a Function whose code cannot be
        lifted (not SX, or with loops), the plain external Function of its code. It has no
        derivatives but, with ``reverse``, the first-order reverse one.

    Raises
    ------
    RuntimeError
        If no C compiler is on PATH, the cache directory cannot be written, the
        compilation fails, or the library does not evaluate ``fun`` to the bit.
    """
    cc = find_compiler()
    if cc is None:
        raise RuntimeError(f"jit: no C compiler on PATH (looked for {', '.join(COMPILERS)})")
    source = numbers = None
    if fun.is_a("SXFunction"):
        try:
            source, numbers = lift_numbers(fun, reverse)
        except LiftError as exc:
            log.debug("jit: %s not lifted (%s)", fun.name(), exc)
    if source is None:  # code of another kind (MX, loops, calls): the numbers stay in it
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
    if numbers is None:
        return ca.external(fun.name(), str(target))  # a plain library, as compiled
    out = Compiled(ca.external(fun.name(), str(target)), numbers, str(target))
    _check_same(fun, out, reverse)
    return out


RECIPE_VERSION = "1"
"""Bump when what a recipe file holds changes."""


@functools.cache
def source_digest() -> str:
    """SHA-256 of getup's sources that build stage graphs (io, model, ocp), of CasADi's
    version and of the process's numerics (pinned or not, libm's variant): part of every
    recipe key, so that an edit of the code, or a process under other numerics, makes new
    recipes."""
    root = Path(__file__).resolve().parents[1]  # the getup package
    h = hashlib.sha256(f"{RECIPE_VERSION}\n{ca.__version__}\n".encode())
    # a recipe holds numbers this process computed: one built under other numerics (libm's
    # FMA variants, say) is another recipe (getup.numerics)
    h.update(f"numerics {numerics.started_pinned()} {numerics.report()['libm']}\n".encode())
    for sub in ("io", "model", "ocp"):
        for path in sorted((root / sub).glob("*.py")):
            h.update(path.name.encode())
            h.update(path.read_bytes())
    return h.hexdigest()


def recipe_path(recipe: str, reverse: bool = False, flags: tuple[str, ...] = FLAGS) -> Path:
    """The recipe file of ``recipe`` (see :func:`compiled_recipe`), existing or not.

    Parameters
    ----------
    recipe : str
        The recipe text.
    reverse : bool
        The recipe's Function is compiled with its reverse derivative.
    flags : tuple of str
        Compiler flags; part of the key.

    Returns
    -------
    Path
        ``<cache>/<sha256>.npz``.
    """
    command = " ".join([Path(find_compiler() or "cc").name, *flags])
    key = hashlib.sha256(f"{source_digest()}\n{command}\n{reverse}\n{recipe}".encode())
    return cache_dir() / f"{key.hexdigest()}.npz"


def compiled_recipe(recipe: str, build: Callable[[], tuple[ca.Function, dict]],
                    reverse: bool = False, flags: tuple[str, ...] = FLAGS,
                    cached_only: bool = False) -> tuple[Compiled | None, dict | None]:
    """:func:`compiled` of the Function ``build`` makes, skipping ``build`` when a recipe file
    for ``recipe`` is in the cache.

    Parameters
    ----------
    recipe : str
        Everything the Function depends on (its kind, the body, the values, the structure),
        as text; with :func:`source_digest`, the flags and ``reverse`` it names the recipe
        file. Two calls with the same recipe must build the same Function.
    build : callable
        Returns the SX Function and a dict of arrays to keep with it (e.g. sparsity
        patterns), returned on later hits without calling ``build``.
    reverse, flags
        As for :func:`compiled`.
    cached_only : bool
        Return (None, None) instead of building and compiling when the recipe is not cached.

    Returns
    -------
    compiled : Compiled
    extras : dict of str to ndarray
        What ``build`` returned with the Function.

    Raises
    ------
    RuntimeError
        As :func:`compiled`.
    """
    path = recipe_path(recipe, reverse, flags)
    if path.exists():
        try:
            with np.load(path) as data:
                library = cache_dir() / f"{data['library']}.so"
                name = str(data["name"])
                numbers = data["numbers"]
                extras = {k: data[k] for k in data.files
                          if k not in ("library", "name", "numbers")}
            if library.exists():
                _mark_used(library)
                _mark_used(path)
                return Compiled(ca.external(name, str(library)), numbers), extras
        except (OSError, ValueError, KeyError):
            pass  # an unreadable recipe is rebuilt
    if cached_only:
        return None, None
    fun, extras = build()
    out = compiled(fun, reverse, flags)
    if not isinstance(out, Compiled):
        return out, extras  # not lifted: no recipe (its numbers are in the code)
    library = Path(out.library).stem
    fd, tmp = tempfile.mkstemp(suffix=".npz", prefix=".recipe-", dir=cache_dir())
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, library=library, name=fun.name(), numbers=np.array(out.numbers).ravel(),
                     **extras)
        os.replace(tmp, path)
    except OSError:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return out, extras


def _check_same(fun: ca.Function, comp: Compiled, reverse: bool) -> None:
    """Raise unless ``comp`` evaluates ``fun`` (and its reverse derivative, if compiled along)
    to the bit at one random point."""
    rng = np.random.default_rng(0)
    args = [ca.DM(fun.sparsity_in(i), rng.uniform(-1.0, 1.0, fun.nnz_in(i)))
            for i in range(fun.n_in())]
    ref, new = fun.call(args), comp.call(args)
    if reverse:
        seeds = [ca.DM(fun.sparsity_out(i), rng.uniform(-1.0, 1.0, fun.nnz_out(i)))
                 for i in range(fun.n_out())]
        ref = ref + fun.reverse(1).call([*args, *ref, *seeds])
        lead = args if comp.numbers is None else [*args, comp.numbers]
        new = new + comp.external.reverse(1).call([*lead, *new, *seeds])
    for a, b in zip(ref, new):
        if not np.array_equal(np.array(a.nonzeros()), np.array(b.nonzeros()), equal_nan=True):
            raise RuntimeError(f"jit: the library of {fun.name()} does not evaluate it to the "
                               f"bit (cache entry {comp.external.name()})")


CACHE_ENTRY = re.compile(r"^[0-9a-f]{64}\.so$")
"""Names of the libraries :func:`compiled` writes (the SHA-256 key); besides them and the
recipe files (:data:`RECIPE_ENTRY`) nothing in the cache directory is listed or removed."""

RECIPE_ENTRY = re.compile(r"^[0-9a-f]{64}\.npz$")
"""Names of the recipe files :func:`compiled_recipe` writes (a few kB each)."""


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
    """Remove the compiled libraries of :func:`cache_dir` unused for over ``older_than_days``
    (and the recipe files unused as long).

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
    for path in cache_dir().iterdir():
        if RECIPE_ENTRY.match(path.name) and path.is_file() and (
                cutoff is None or path.stat().st_mtime < cutoff):
            path.unlink(missing_ok=True)
    for path in cache_entries():
        st = path.stat()
        if cutoff is not None and st.st_mtime >= cutoff:
            continue
        path.unlink(missing_ok=True)
        files, nbytes = files + 1, nbytes + st.st_size
    return files, nbytes
