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

import casadi as ca
import numpy as np

from getup.ocp.jit import compiled


def _scatter(n_rows: int, n_cols: int, rows: np.ndarray, cols: np.ndarray,
             weights: np.ndarray) -> tuple[ca.Sparsity, ca.DM]:
    """Sparsity of the (n_rows, n_cols) matrix with entries at (rows, cols), and the constant
    matrix A (nnz, len(rows)) such that nonzeros = A @ (weights * source values).

    Repeated (row, col) pairs are summed.
    """
    key = cols.astype(np.int64) * n_rows + rows.astype(np.int64)
    uniq, inverse = np.unique(key, return_inverse=True)
    sp = ca.Sparsity.triplet(n_rows, n_cols, (uniq % n_rows).tolist(), (uniq // n_rows).tolist())
    A = ca.DM.triplet(inverse.tolist(), list(range(len(rows))), weights.tolist(), len(uniq),
                      len(rows))
    return sp, A


class Assembly:
    """Exact first and second derivatives of ``sum_k l(z_k)`` and ``c(z_k)`` over N stages.

    Parameters
    ----------
    stage : casadi.Function
        SX Function ``(z) -> (c, l)`` with z (nz,), c (nc,) and l (1,).
    select : ndarray of int, shape (nz, N)
        Index into x of each stage input, or -1 where the input is fixed.
    scale : ndarray, shape (nz, N)
        d z / d x of each selected input (the variable's scale).
    n : int
        Length of x.
    extra_hessian : casadi.DM, optional
        Constant Hessian (n, n) of an extra cost term, added times lam_f.
    jit : bool
        Compile the stage Jacobian and Hessian functions to C (:func:`getup.ocp.jit.compiled`)
        before mapping them.
    """

    def __init__(self, stage: ca.Function, select: np.ndarray, scale: np.ndarray, n: int,
                 extra_hessian: ca.DM | None = None, jit: bool = False) -> None:
        z = ca.SX.sym("z", stage.size1_in(0))
        c, l = stage(z)
        nc, nz = c.shape[0], z.shape[0]
        N = select.shape[1]
        self.N, self.nc, self.n = N, nc, n
        lam = ca.SX.sym("lam", nc)
        sigma = ca.SX.sym("sigma")
        Jz = ca.jacobian(c, z)
        Hz = ca.hessian(sigma * l + ca.dot(lam, c), z)[0]
        jac = ca.Function("stage_jac", [z], [ca.vertcat(*Jz.nonzeros())])
        hess = ca.Function("stage_hess", [z, sigma, lam], [ca.vertcat(*Hz.nonzeros())])
        if jit:
            jac, hess = compiled(jac), compiled(hess)
        self.jac_stage, self.hess_stage = jac.map(N), hess.map(N)
        # Jacobian: stage k's row r is global row k * nc + r.
        jr, jc = (np.asarray(v) for v in Jz.sparsity().get_triplet())
        k = np.repeat(np.arange(N), len(jr))
        rows = np.tile(jr, N) + k * nc
        sel = select[np.tile(jc, N), k]
        keep = sel >= 0
        w = scale[np.tile(jc, N), k]
        self.jac_sp, self.jac_A = _scatter(N * nc, n, rows[keep], sel[keep], w[keep])
        self.jac_keep = np.flatnonzero(keep)
        # Hessian (upper triangle): entry (a, b) of stage k goes to (x index of a, of b).
        hr, hc = (np.asarray(v) for v in Hz.sparsity().get_triplet())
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
