"""Derivatives of a stage-separable NLP, assembled from per-stage derivative functions.

The NLP of :mod:`getup.ocp.problem` is a sum of N stages: stage k sees only its own inputs
z_k = (q_k, qd_k, q_(k+1), qd_(k+1), u_k[, fc_k]), an affine function of x (each entry
is either fixed or one scaled variable), and owns its own constraint rows. So the
constraint Jacobian and the Hessian of the Lagrangian are sums of small stage blocks:

    J[rows_k, :]  = dc_k/dz_k  dz_k/dx,        H = sum_k dz_k/dx^T  d2 L_k/dz_k^2  dz_k/dx.

:class:`Assembly` differentiates the stage once (SX), maps the derivative functions over
the N stages, and scatters their nonzeros into the global sparse matrices with one
constant sparse matrix-vector product. This replaces CasADi's differentiation of the
whole expanded graph, which took about 1.4 s to build for N = 100 (measured).
"""

from __future__ import annotations

from collections.abc import Callable

import casadi as ca
import numpy as np

from getup.ocp.jit import compiled, compiled_recipe


def _scatter(n_rows: int, n_cols: int, rows: np.ndarray, cols: np.ndarray,
             weights: np.ndarray) -> tuple[ca.Sparsity, ca.DM]:
    """Sparsity of the (n_rows, n_cols) matrix with entries at (rows, cols), and the constant
    matrix A (nnz, len(rows)) such that nonzeros = A @ (weights * source values).

    Repeated (row, col) pairs are summed.
    """
    key = cols.astype(np.int64) * n_rows + rows.astype(np.int64)
    uniq, inverse = np.unique(key, return_inverse=True)  # sorted keys: column-major order
    colind = np.searchsorted(uniq // n_rows, np.arange(n_cols + 1))
    sp = ca.Sparsity(n_rows, n_cols, colind.tolist(), (uniq % n_rows).tolist())
    # A has one entry a column: (inverse[j], j) = weights[j]
    A_sp = ca.Sparsity(len(uniq), len(rows), list(range(len(rows) + 1)), inverse.tolist())
    return sp, ca.DM(A_sp, weights.tolist())


class StageDerivatives:
    """The Jacobian and Lagrangian Hessian functions of one stage, built or from the cache.

    Parameters
    ----------
    stage : callable
        Returns the SX Function ``(z) -> (c, l)`` with z (nz,), c (nc,) and l (1,); called
        only when the derivatives are built here (not on a recipe hit).
    jit : bool or 'cached'
        Compile the two functions to C (:mod:`getup.ocp.jit`); 'cached': use compiled ones
        only if the cache has them, else the SX functions (nothing is compiled here).
    recipe : str, optional
        What the stage depends on (see :func:`getup.ocp.jit.compiled_recipe`); with ``jit``,
        a cached recipe skips building the derivatives altogether.

    Attributes
    ----------
    jac : casadi.Function or Compiled
        ``(z) -> nonzeros of dc/dz`` (column).
    hess : casadi.Function or Compiled
        ``(z, sigma, lam) -> nonzeros of d2 (sigma l + lam^T c) / dz2`` (column).
    jac_rc, hess_rc : tuple of ndarray
        Row and column of each nonzero, in output order.
    nz, nc : int
    """

    def __init__(self, stage: Callable[[], ca.Function], jit: bool | str = False,
                 recipe: str | None = None) -> None:
        graph: dict = {}

        def symbols():
            if not graph:
                fun = stage()
                z = ca.SX.sym("z", fun.size1_in(0))
                c, l = fun(z)
                graph.update(z=z, c=c, l=l, lam=ca.SX.sym("lam", c.shape[0]),
                             sigma=ca.SX.sym("sigma"))
            return graph

        def build(kind: str) -> tuple[ca.Function, dict]:
            g = symbols()
            z, c = g["z"], g["c"]
            if kind == "jac":
                M = ca.jacobian(c, z)
                fun = ca.Function("stage_jac", [z], [ca.vertcat(*M.nonzeros())])
            else:
                M = ca.hessian(g["sigma"] * g["l"] + ca.dot(g["lam"], c), z)[0]
                fun = ca.Function("stage_hess", [z, g["sigma"], g["lam"]],
                                  [ca.vertcat(*M.nonzeros())])
            rows, cols = (np.asarray(v) for v in M.sparsity().get_triplet())
            return fun, {"rows": rows, "cols": cols, "nz": np.array(z.shape[0]),
                         "nc": np.array(c.shape[0])}

        self.compiled: dict[str, bool] = {}
        for kind in ("jac", "hess"):
            fun = None
            if jit and recipe is not None:
                fun, extras = compiled_recipe(f"{recipe}\n{kind}", lambda k=kind: build(k),
                                              cached_only=jit == "cached")
            if fun is None:
                fun, extras = build(kind)
                if jit is True:
                    fun = compiled(fun)
            self.compiled[kind] = jit is True or not isinstance(fun, ca.Function)
            setattr(self, kind, fun)
            setattr(self, f"{kind}_rc", (extras["rows"], extras["cols"]))
            self.nz, self.nc = int(extras["nz"]), int(extras["nc"])


class Assembly:
    """Exact first and second derivatives of ``sum_k l(z_k)`` and ``c(z_k)`` over N stages.

    Parameters
    ----------
    stage : callable
        Returns the SX Function ``(z) -> (c, l)`` with z (nz,), c (nc,) and l (1,); called
        only when the derivatives are built (see :class:`StageDerivatives`).
    select : ndarray of int, shape (nz, N)
        Index into x of each stage input, or -1 where the input is fixed.
    scale : ndarray, shape (nz, N)
        d z / d x of each selected input (the variable's scale).
    n : int
        Length of x.
    extra_hessian : casadi.DM, optional
        Constant Hessian (n, n) of an extra cost term, added times lam_f.
    jit : bool or 'cached'
        See :class:`StageDerivatives`.
    recipe : str, optional
        See :class:`StageDerivatives`.
    """

    def __init__(self, stage: Callable[[], ca.Function], select: np.ndarray,
                 scale: np.ndarray, n: int, extra_hessian: ca.DM | None = None,
                 jit: bool | str = False, recipe: str | None = None) -> None:
        d = StageDerivatives(stage, jit, recipe)
        self.compiled = d.compiled
        nc, nz = d.nc, d.nz
        N = select.shape[1]
        self.N, self.nc, self.n = N, nc, n
        self.jac_stage, self.hess_stage = d.jac.map(N), d.hess.map(N)
        # Jacobian: stage k's row r is global row k * nc + r.
        jr, jc = d.jac_rc
        k = np.repeat(np.arange(N), len(jr))
        rows = np.tile(jr, N) + k * nc
        sel = select[np.tile(jc, N), k]
        keep = sel >= 0
        w = scale[np.tile(jc, N), k]
        self.jac_sp, self.jac_A = _scatter(N * nc, n, rows[keep], sel[keep], w[keep])
        self.jac_keep = np.flatnonzero(keep)
        # Hessian (upper triangle): entry (a, b) of stage k goes to (x index of a, of b).
        hr, hc = d.hess_rc
        k = np.repeat(np.arange(N), len(hr))
        ia, ib = select[np.tile(hr, N), k], select[np.tile(hc, N), k]
        w = scale[np.tile(hr, N), k] * scale[np.tile(hc, N), k]
        keep = (ia >= 0) & (ib >= 0) & (ia <= ib)
        rows, cols, weights = ia[keep], ib[keep], w[keep]
        self.hess_keep = np.flatnonzero(keep)
        self.n_stage_hess = len(self.hess_keep)
        if extra_hessian is not None:
            er, ec = (np.asarray(v) for v in ca.triu(extra_hessian).sparsity().get_triplet())
            ev = np.array(ca.triu(extra_hessian).nonzeros())
            rows, cols = np.r_[rows, er], np.r_[cols, ec]
            weights = np.r_[weights, np.ones(len(er))]
            self.extra_values = ca.DM(ev)
        else:
            self.extra_values = ca.DM(0, 1)
        self.hess_sp, self.hess_A = _scatter(n, n, rows, cols, weights)
        self.nz = nz

    def jacobian(self, Z: ca.MX) -> ca.MX:
        """Sparse constraint Jacobian d c / d x.

        Parameters
        ----------
        Z : casadi.MX (nz, N)
            Stage inputs, column k = z_k.

        Returns
        -------
        casadi.MX (N nc, n)
            Sparse; stage k's row r is row k nc + r.
        """
        vals = ca.vec(self.jac_stage(Z))[self.jac_keep.tolist()]
        return ca.MX(self.jac_sp, ca.mtimes(self.jac_A, vals))

    def hessian(self, Z: ca.MX, lam_f: ca.MX, lam_g: ca.MX) -> ca.MX:
        """Upper triangle of the Hessian of lam_f f + lam_g^T g with respect to x.

        Parameters
        ----------
        Z : casadi.MX (nz, N)
            Stage inputs, column k = z_k.
        lam_f : casadi.MX (1, 1)
            Cost multiplier.
        lam_g : casadi.MX (N nc, 1)
            Constraint multipliers, stage by stage as the Jacobian rows.

        Returns
        -------
        casadi.MX (n, n)
            Sparse, upper triangle only (plus ``lam_f`` times ``extra_hessian``).
        """
        lam = ca.reshape(lam_g, self.nc, self.N)
        vals = ca.vec(self.hess_stage(Z, ca.repmat(lam_f, 1, self.N), lam))
        vals = vals[self.hess_keep.tolist()]
        if self.extra_values.numel():
            vals = ca.vertcat(vals, lam_f * self.extra_values)
        return ca.MX(self.hess_sp, ca.mtimes(self.hess_A, vals))
