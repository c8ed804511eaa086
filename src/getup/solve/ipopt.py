"""The one module that calls the NLP solver (CasADi ``nlpsol`` with IPOPT + MUMPS).

:func:`solve` builds the solver for an ``{x, f, g}`` NLP, runs it from a start point and
returns a :class:`SolveResult` with the solution, IPOPT's status, iteration count, timings
(wall time split into function/derivative evaluation and the rest, from ``stats()``) and
IPOPT's own log. While IPOPT runs, its iteration lines are read from a pipe and passed to
a ``progress`` callback; Ctrl-C asks IPOPT to stop at the end of the current iteration
(status ``User_Requested_Stop``, reported as interrupted) instead of killing the process.
"""

from __future__ import annotations

import functools
import math
import os
import re
import signal
import sys
import threading
import time
from collections.abc import Callable, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

LINEAR_SOLVER = "mumps"
"""HSL's MA57 (the paper's choice) is not available from PyPI; MUMPS ships with CasADi."""

EVAL_KEYS = ("nlp_f", "nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l", "nlp_grad")
_ITER_LINE = re.compile(r"^\s*(\d+)r?\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s")

Progress = Callable[[int, float, float, float], None]
"""progress(iteration, objective, inf_pr, inf_du), called for every IPOPT iteration line."""


@dataclass(frozen=True)
class SolverSettings:
    """IPOPT settings of one solve.

    Attributes
    ----------
    hessian : {'exact', 'limited-memory'}
    max_iter : int
    tol : float
        IPOPT's ``tol`` on the scaled NLP error.
    warm_start : bool
        Start from given multipliers with IPOPT's warm-start options.
    extra : tuple of (str, value)
        Further ``ipopt.*`` options, e.g. (('mu_strategy', 'adaptive'),).
    """

    hessian: str = "exact"
    max_iter: int = 3000
    tol: float = 1e-6
    warm_start: bool = False
    extra: tuple[tuple[str, Any], ...] = ()

    def ipopt_options(self) -> dict[str, Any]:
        """The ``ipopt.*`` option dictionary handed to nlpsol."""
        opts: dict[str, Any] = {
            "linear_solver": LINEAR_SOLVER, "sb": "yes", "print_level": 5,
            "hessian_approximation": self.hessian, "max_iter": self.max_iter, "tol": self.tol,
            "acceptable_tol": max(self.tol * 100, 1e-4), "acceptable_iter": 15,
        }
        if self.warm_start:
            opts.update({"warm_start_init_point": "yes", "warm_start_bound_push": 1e-6,
                         "warm_start_mult_bound_push": 1e-6, "mu_init": 1e-6})
        opts.update(dict(self.extra))
        return opts


@dataclass
class SolveResult:
    """Outcome of one IPOPT run.

    Attributes
    ----------
    x, lam_x : ndarray (n,)
        Last iterate and bound multipliers.
    lam_g : ndarray (m,)
    objective : float
    status : str
        IPOPT's return status (``Solve_Succeeded``, ``Infeasible_Problem_Detected`` ...).
    success : bool
    interrupted : bool
        Stopped by Ctrl-C.
    iterations : int
    build_s, solve_s : float
        Wall time to construct the solver (graph expansion, derivatives) and to solve, s.
    eval_s : float
        Part of ``solve_s`` spent evaluating functions and derivatives, s.
    timings : dict
        ``t_wall_*`` entries of ``stats()``, s.
    log : str
        IPOPT's output.
    options : dict
        The IPOPT options used.
    """

    x: np.ndarray
    lam_x: np.ndarray
    lam_g: np.ndarray
    objective: float
    status: str
    success: bool
    interrupted: bool
    iterations: int
    build_s: float
    solve_s: float
    eval_s: float
    timings: dict[str, float] = field(default_factory=dict)
    log: str = ""
    options: dict[str, Any] = field(default_factory=dict)


class _StopFlag(ca.Callback):
    """IPOPT iteration callback that asks for a stop once ``flag`` is set."""

    def __init__(self, nx: int, ng: int, flag: threading.Event) -> None:
        ca.Callback.__init__(self)
        self.nx, self.ng, self.flag = nx, ng, flag
        self.construct("stop_flag", {})

    def get_n_in(self) -> int:
        return ca.nlpsol_n_out()

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return ca.nlpsol_out(i)

    def get_name_out(self, i: int) -> str:
        return "ret"

    def get_sparsity_in(self, i: int) -> ca.Sparsity:
        name = ca.nlpsol_out(i)
        sizes = {"f": 1, "x": self.nx, "lam_x": self.nx, "g": self.ng, "lam_g": self.ng}
        return ca.Sparsity.dense(sizes[name]) if name in sizes else ca.Sparsity(0, 0)

    def eval(self, arg: list) -> list:
        return [1 if self.flag.is_set() else 0]


@contextmanager
def _captured_stdout(lines: list[str], progress: Progress | None):
    """Route IPOPT's output into ``lines`` while the block runs.

    CasADi prints through Python's ``sys.stdout`` (which a live display such as rich's may
    have replaced) and C code prints to file descriptor 1: both are pointed at one pipe.
    """
    sys.stdout.flush()
    read_fd, write_fd = os.pipe()
    saved = os.dup(1)
    os.dup2(write_fd, 1)
    os.close(write_fd)
    saved_stream = sys.stdout
    sys.stdout = open(1, "w", buffering=1, closefd=False)  # closed in the finally block

    def reader() -> None:
        with os.fdopen(read_fd, errors="replace") as fh:
            for line in fh:
                lines.append(line.rstrip("\n"))
                match = _ITER_LINE.match(line)
                if progress is not None and match:
                    it, obj, pr, du = match.groups()
                    progress(int(it), float(obj), float(pr), float(du))

    thread = threading.Thread(target=reader, daemon=True)
    thread.start()
    try:
        yield
    finally:
        sys.stdout.close()
        sys.stdout = saved_stream
        os.dup2(saved, 1)
        os.close(saved)
        thread.join(timeout=5.0)


@contextmanager
def _stop_on_sigint(flag: threading.Event):
    """While the block runs, Ctrl-C sets ``flag`` instead of raising KeyboardInterrupt."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, lambda signum, frame: flag.set())
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def solve(nlp: Mapping[str, ca.MX], bounds: Mapping[str, np.ndarray], x0: np.ndarray,
          settings: SolverSettings, *, lam_x0: np.ndarray | None = None,
          lam_g0: np.ndarray | None = None, progress: Progress | None = None,
          functions: Mapping[str, ca.Function] | None = None) -> SolveResult:
    """Solve ``min f(x) s.t. lbg <= g(x) <= ubg, lbx <= x <= ubx`` with IPOPT.

    Parameters
    ----------
    nlp : dict with 'x', 'f', 'g'
        CasADi expressions (MX graphs are expanded to SX).
    bounds : dict with 'lbx', 'ubx', 'lbg', 'ubg'
    x0 : ndarray (n,)
        Start point (clipped into the bounds).
    settings : SolverSettings
    lam_x0, lam_g0 : ndarray, optional
        Multipliers for a primal-dual warm start (with ``settings.warm_start``).
    progress : callable, optional
        See :data:`Progress`.
    functions : dict, optional
        Derivative functions for nlpsol ('jac_g', 'hess_lag', 'grad_f'); the graph is then
        used as given (no expansion), else CasADi differentiates the expanded graph.
    """
    flag = threading.Event()
    nx, ng = nlp["x"].shape[0], nlp["g"].shape[0]
    stop = _StopFlag(nx, ng, flag)
    ipopt = settings.ipopt_options()
    opts = {"expand": not functions, "print_time": False, "iteration_callback": stop,
            "ipopt": ipopt, "error_on_fail": False, **(functions or {})}
    t0 = time.perf_counter()
    solver = ca.nlpsol("nlp", "ipopt", dict(nlp), opts)
    build_s = time.perf_counter() - t0
    x0 = np.clip(np.asarray(x0, dtype=float), bounds["lbx"], bounds["ubx"])
    args = {"x0": x0}
    args.update({k: np.asarray(bounds[k], dtype=float) for k in ("lbx", "ubx", "lbg", "ubg")})
    if settings.warm_start and lam_g0 is not None:
        args["lam_g0"] = lam_g0
    if settings.warm_start and lam_x0 is not None:
        args["lam_x0"] = lam_x0
    lines: list[str] = []
    t1 = time.perf_counter()
    with _stop_on_sigint(flag), _captured_stdout(lines, progress):
        sol = solver(**args)
    solve_s = time.perf_counter() - t1
    stats = solver.stats()
    timings = {k: float(v) for k, v in stats.items() if k.startswith("t_wall_")}
    eval_s = sum(timings.get(f"t_wall_{k}", 0.0) for k in EVAL_KEYS)
    status = str(stats.get("return_status", "unknown"))
    return SolveResult(
        x=np.array(sol["x"]).ravel(), lam_x=np.array(sol["lam_x"]).ravel(),
        lam_g=np.array(sol["lam_g"]).ravel(), objective=float(sol["f"]), status=status,
        success=bool(stats.get("success", False)), interrupted=flag.is_set(),
        iterations=int(stats.get("iter_count", 0)), build_s=build_s, solve_s=solve_s,
        eval_s=eval_s, timings=timings, log="\n".join(lines), options=ipopt)


RESERVED_OPTIONS = {
    "linear_solver": "getup runs MUMPS and records it", "print_level": "getup reads the log",
    "sb": "getup reads the log", "hessian_approximation": "use the stage's hessian",
    "max_iter": "use the stage's max_iter", "tol": "use the stage's tol",
    "output_file": "getup keeps each stage's log in the run folder",
    "file_print_level": "getup keeps each stage's log in the run folder",
    "print_user_options": "getup reads the log",
}
"""IPOPT options a stage plan may not set, and why (getup sets them itself). A plan's value
of the other options getup sets (``acceptable_tol``, ``acceptable_iter``, and the warm-start
options of a primal-dual stage, see :meth:`SolverSettings.ipopt_options`) wins over getup's."""

_USER_OPTION = re.compile(r"^\s*(\S+) = (\S+)\s+(yes|no)\s*$")


def _option_complaint(lines: list[str]) -> str:
    """IPOPT's complaint about an option value in one line, with the allowed values."""
    said = [line.strip() for line in lines if line.strip()]
    if not said:
        return ""
    first = said[0].replace(" Check the option documentation.", "")
    ranges = [line for line in said if "<" in line and "(" in line]
    if ranges:
        return f"{first} Allowed: {ranges[0]} (default in brackets)."
    if "Valid Settings:" in said:
        names = [line.split(" (")[0] for line in said[said.index("Valid Settings:") + 1:]
                 if not line.startswith("Default:")]
        return f"{first} Allowed: {', '.join(names)}."
    return first


def _same_value(given: Any, echoed: str) -> bool:
    """Whether IPOPT's echo of an option is the value given (numbers to 1e-6 relative)."""
    if isinstance(given, str):
        return given.lower() == echoed.lower()
    try:
        used = float(echoed)
    except ValueError:
        return False
    return abs(used - given) <= 1e-6 * max(abs(given), 1e-300)


def _try_options(options: Mapping[str, Any]) -> tuple[str | None, list[str]]:
    """Run IPOPT on a one-variable problem with ``options``; (complaint or None, its log)."""
    x = ca.SX.sym("x")
    opts = {"print_time": False, "error_on_fail": False,
            "ipopt": {**options, "print_level": 3, "sb": "yes", "max_iter": 0,
                      "print_user_options": "yes"}}
    lines: list[str] = []
    try:
        with _captured_stdout(lines, None):
            solver = ca.nlpsol("check", "ipopt", {"x": x, "f": x**2}, opts)
            solver(x0=1.0)
    except RuntimeError as exc:
        last = str(exc).strip().splitlines()[-1].split(": ", 1)[-1]
        if last == "type mismatch":
            kind = "a string" if all(isinstance(v, str) for v in options.values()) else "a number"
            last = f"type mismatch: IPOPT expects another type than {kind} here"
        return _option_complaint(lines) or last, lines
    status = str(solver.stats().get("return_status", ""))
    return ("IPOPT reports an invalid option" if status == "Invalid_Option" else None), lines


def check_ipopt_options(options: Mapping[str, Any]) -> str | None:
    """Why IPOPT would refuse ``options`` (one line), or None if it takes them as given.

    Builds and runs a one-variable problem with the options (no iteration), so that option
    names, types and ranges are checked by IPOPT itself before any real solve; a value IPOPT
    would change (a fraction for an integer option, a number beyond its type) is refused too.
    """
    for name, value in options.items():
        if name in RESERVED_OPTIONS:
            return f"set by getup ({RESERVED_OPTIONS[name]})"
        if isinstance(value, float) and not math.isfinite(value):
            return f"{value!r} is not a finite number"
    complaint, lines = _try_options(options)
    if complaint:
        return complaint
    echoed = {m.group(1): m.group(2) for m in map(_USER_OPTION.match, lines) if m}
    for name, value in options.items():
        if name in echoed and not _same_value(value, echoed[name]):
            return f"IPOPT would use {echoed[name]}, not {value!r}"
    return None


@functools.cache
def ipopt_version() -> str:
    """IPOPT's version as printed in its banner ('unknown' if it cannot be read)."""
    x = ca.MX.sym("x")
    lines: list[str] = []
    opts = {"print_time": False, "ipopt": {"print_level": 5, "sb": "no", "max_iter": 0}}
    solver = ca.nlpsol("v", "ipopt", {"x": x, "f": x**2}, opts)
    with _captured_stdout(lines, None):
        solver(x0=1.0)
    for line in lines:
        match = re.search(r"This is Ipopt version ([0-9.]+)", line)
        if match:
            return match.group(1)
    return "unknown"
