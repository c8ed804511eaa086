"""Pinned numerics: the same iterates on every x86-64 machine.

IPOPT's path through a long solve is chaotic: a last-bit difference in one evaluation sends a
700-iteration stage elsewhere. Three libraries in a solver process pick their code by the CPU
they run on, and each gives other last bits on another CPU:

- glibc's libm (``sin``, ``cos``, ``exp``, ``log``, ``pow`` of the compiled stage functions,
  of CasADi and of IPOPT's barrier) has FMA, AVX and SSE2 variants, chosen when the process
  starts;
- NumPy dispatches its loops (``sin``, ``exp``, reductions ...) to AVX2 or AVX-512 code where
  the CPU has it;
- NumPy's OpenBLAS picks its kernels (Haswell, SkylakeX, Zen ...) by the CPU.

CasADi's own OpenBLAS, under MUMPS, is built for one target (CORE2) and needs nothing.

:data:`PINNED` names the baseline path of each: libm's SSE2 variants (the glibc tunable
``glibc.cpu.hwcaps``), NumPy's x86-64-v2 baseline loops (``NPY_DISABLE_CPU_FEATURES``) and
OpenBLAS's Nehalem kernels (``OPENBLAS_CORETYPE``), every one of which every x86-64 CPU that
runs NumPy 2.4 has, with one thread. libm and OpenBLAS read them only when the process
starts, so a process is pinned from its first instruction or not at all: the command line
re-executes itself under them (:func:`exec_pinned`), its child processes inherit them, and
``python -m getup.numerics CMD ...`` runs any other command (a script using the Python API,
the test suite) under them. ``GETUP_NUMERICS=native`` turns the pin off. :func:`report` is
what a run's provenance records; what it finds is looked up once a process (the start
environment, NumPy's targets, each loaded OpenBLAS's kernels), only a library not loaded yet
is looked for again (MUMPS's OpenBLAS loads with the first IPOPT solver).

This module imports nothing of getup (any module may use it).
"""

from __future__ import annotations

import ctypes
import functools
import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from types import MappingProxyType

HWCAPS = "-AVX,-AVX2,-FMA,-FMA4,-AVX512F"
"""glibc's ``glibc.cpu.hwcaps`` tunable: libm's ifuncs resolve to their SSE2 variants."""

PINNED = {
    "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR",
    "OPENBLAS_CORETYPE": "Nehalem",
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
}
"""Environment variables of a pinned process, besides the glibc tunable of :data:`HWCAPS`."""

SWITCH = "GETUP_NUMERICS"
"""``native`` turns the pin off (the libraries' own choices; iterates depend on the CPU)."""


def _tunables(existing: str | None) -> str:
    """``GLIBC_TUNABLES`` with ``glibc.cpu.hwcaps`` set to :data:`HWCAPS`, others kept."""
    kept = [t for t in (existing or "").split(":")
            if t and not t.startswith("glibc.cpu.hwcaps=")]
    return ":".join([*kept, f"glibc.cpu.hwcaps={HWCAPS}"])


def pinned_env(base: Mapping[str, str] | None = None) -> dict[str, str]:
    """``base`` (default ``os.environ``) with the pinned numerics set.

    Parameters
    ----------
    base : mapping of str to str, optional
        The environment to start from; its other variables (and other glibc tunables) stay.

    Returns
    -------
    dict of str to str
    """
    env = dict(os.environ if base is None else base)
    env.update(PINNED)
    env["GLIBC_TUNABLES"] = _tunables(env.get("GLIBC_TUNABLES"))
    return env


def child_env(base: Mapping[str, str] | None = None) -> dict[str, str]:
    """The environment a solver child process starts with: :func:`pinned_env` of ``base``,
    or ``base`` itself when ``GETUP_NUMERICS=native`` turns the pin off."""
    base = dict(os.environ if base is None else base)
    return pinned_env(base) if base.get(SWITCH, "").strip().lower() != "native" else base


@functools.cache
def _start_env() -> Mapping[str, str]:
    """The environment this process started with (what glibc and OpenBLAS read), read
    once: it does not change while the process runs."""
    try:
        raw = Path("/proc/self/environ").read_bytes()
    except OSError:
        return MappingProxyType(dict(os.environ))
    pairs = (item.split(b"=", 1) for item in raw.split(b"\0") if b"=" in item)
    return MappingProxyType({k.decode(errors="replace"): v.decode(errors="replace")
                             for k, v in pairs})


def wanted() -> bool:
    """Whether the pin is asked for (``GETUP_NUMERICS`` is not ``native``)."""
    return os.environ.get(SWITCH, "").strip().lower() != "native"


def started_pinned(env: Mapping[str, str] | None = None) -> bool:
    """Whether the process started under :func:`pinned_env` (default: this process).

    Parameters
    ----------
    env : mapping of str to str, optional
        An environment to judge instead of the one this process started with.
    """
    env = _start_env() if env is None else env
    want = pinned_env(env)
    return all(env.get(k) == want[k] for k in (*PINNED, "GLIBC_TUNABLES"))


def exec_pinned(argv: Sequence[str]) -> None:
    """Re-execute this Python with ``argv`` under the pinned numerics, unless it already runs
    under them, the pin is turned off, or the platform is not Linux (then return).

    Parameters
    ----------
    argv : sequence of str
        The arguments after the interpreter, e.g. ``["-m", "getup", "solve", "T1"]``.
    """
    if not sys.platform.startswith("linux") or not wanted() or started_pinned():
        return
    sys.stdout.flush()
    sys.stderr.flush()
    os.execve(sys.executable, [sys.executable, *argv], pinned_env())


def _numpy_simd() -> list[str] | None:
    """NumPy's dispatch targets enabled in this process (None if NumPy is not loaded)."""
    if "numpy" not in sys.modules:
        return None
    return list(_numpy_targets())


@functools.cache
def _numpy_targets() -> tuple[str, ...]:
    """NumPy's enabled dispatch targets, read once (NumPy picks them when it loads)."""
    from numpy._core import _multiarray_umath as umath

    return tuple(t for t in umath.__cpu_dispatch__ if umath.__cpu_features__.get(t))


_CORES: dict[tuple[str, str], str] = {}
"""The core names :func:`_openblas_core` has found, by (fragment, symbol): a loaded library
stays loaded, and its kernels chosen."""


def _openblas_core(fragment: str, symbol: str) -> str | None:
    """The core name of the loaded OpenBLAS whose file name holds ``fragment`` (None while
    no such library is loaded); asked of the library once a process."""
    if (fragment, symbol) in _CORES:
        return _CORES[fragment, symbol]
    try:
        maps = Path("/proc/self/maps").read_text()
    except OSError:
        return None
    paths = sorted({line.split()[-1] for line in maps.splitlines()
                    if fragment in line and line.split()[-1].startswith("/")})
    for path in paths:
        try:
            fun = getattr(ctypes.CDLL(path), symbol)
        except (OSError, AttributeError):
            continue
        fun.restype = ctypes.c_char_p
        _CORES[fragment, symbol] = fun().decode()
        return _CORES[fragment, symbol]
    return None


def report() -> dict:
    """What the run's provenance records of this process's numerics.

    Returns
    -------
    dict
        ``pinned`` (the process started under :func:`pinned_env`), ``libm`` (the hwcaps
        tunable it started with, or ``"native"``), ``numpy_simd`` (NumPy's enabled dispatch
        targets, [] = its x86-64-v2 baseline), ``numpy_blas`` and ``mumps_blas`` (the
        OpenBLAS kernels NumPy and MUMPS run), ``threads``.
    """
    env = _start_env()
    hwcaps = [t for t in env.get("GLIBC_TUNABLES", "").split(":")
              if t.startswith("glibc.cpu.hwcaps=")]
    return {"pinned": started_pinned(env),
            "libm": hwcaps[0].split("=", 1)[1] if hwcaps else "native",
            "numpy_simd": _numpy_simd(),
            "numpy_blas": _openblas_core("scipy_openblas", "scipy_openblas_get_corename64_"),
            "mumps_blas": _openblas_core("casadi-tp-openblas", "openblas_get_corename"),
            "threads": env.get("OMP_NUM_THREADS")}


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m getup.numerics CMD [ARGS...]``: run CMD under the pinned numerics."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help"):
        print("usage: python -m getup.numerics CMD [ARGS...]  (run CMD with getup's pinned "
              "numerics: the iterates of `getup solve` on any x86-64 machine)")
        return 0 if args else 2
    try:
        os.execvpe(args[0], args, pinned_env())
    except OSError as exc:
        print(f"getup.numerics: cannot run {args[0]}: {exc.strerror}", file=sys.stderr)
        return 2
    return 0  # pragma: no cover (execvpe does not return)


if __name__ == "__main__":
    sys.exit(main())
