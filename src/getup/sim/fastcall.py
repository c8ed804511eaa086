"""Low-overhead calls of compiled CasADi Functions from Python.

A plain ``f(x, u)`` call costs 30-80 us on this machine in argument conversion alone,
more than the compiled step itself; :class:`FastCall` binds preallocated NumPy arrays to
the Function's inputs and outputs once (``Function.buffer``) and then evaluates in about
1 us. Every input and output must be dense (build outputs with ``ca.densify``).
:func:`stdout_silenced` keeps what a CasADi plugin prints (qpOASES's licence) off stdout.
"""

from __future__ import annotations

import contextlib
import ctypes
import io
import os
import sys

import casadi as ca
import numpy as np


class FastCall:
    """Evaluate ``fun`` on bound NumPy buffers.

    Parameters
    ----------
    fun : casadi.Function
        Dense inputs and outputs; column-major storage, so a (r, c) output is read back
        with :meth:`out` as an (r, c) array.

    Attributes
    ----------
    args : list of ndarray
        One flat float64 array per input; write into them (``args[i][:] = ...``).
    res : list of ndarray
        One flat float64 array per output, filled by :meth:`__call__`.
    """

    def __init__(self, fun: ca.Function) -> None:
        for i in range(fun.n_in()):
            if not fun.sparsity_in(i).is_dense():
                raise ValueError(f"{fun.name()}: input {fun.name_in(i)} is not dense")
        for i in range(fun.n_out()):
            if not fun.sparsity_out(i).is_dense():
                raise ValueError(f"{fun.name()}: output {fun.name_out(i)} is not dense")
        self.fun = fun
        self.args = [np.zeros(fun.nnz_in(i)) for i in range(fun.n_in())]
        self.res = [np.zeros(fun.nnz_out(i)) for i in range(fun.n_out())]
        self._shapes = [fun.size_out(i) for i in range(fun.n_out())]
        self._buf, self._eval = fun.buffer()
        for i, a in enumerate(self.args):
            self._buf.set_arg(i, memoryview(a))
        for i, r in enumerate(self.res):
            self._buf.set_res(i, memoryview(r))

    def __call__(self, *inputs: np.ndarray) -> list[np.ndarray]:
        """Copy ``inputs`` (any that are not None) into the buffers, evaluate, return ``res``."""
        for buf, value in zip(self.args, inputs):
            if value is not None:
                buf[:] = np.ravel(value, order="F")
        self._eval()
        return self.res

    def out(self, i: int) -> np.ndarray:
        """Output i as a new array of its (rows, cols) shape."""
        r, c = self._shapes[i]
        return self.res[i].reshape((r, c), order="F").copy()


@contextlib.contextmanager
def stdout_silenced():
    """Standard output discarded for the block: Python's (where CasADi sends what its
    plugins print) and C's (file descriptor 1, when the process has one)."""
    if sys.stdout is not None:
        sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:   # no file descriptor 1: only Python's output to silence
        with contextlib.redirect_stdout(io.StringIO()):
            yield
        return
    try:
        with open(os.devnull, "w") as null, contextlib.redirect_stdout(io.StringIO()):
            os.dup2(null.fileno(), 1)
            yield
    finally:
        ctypes.CDLL(None).fflush(None)   # what C buffered goes to /dev/null too
        os.dup2(saved, 1)
        os.close(saved)
