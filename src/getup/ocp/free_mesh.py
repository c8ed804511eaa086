"""A stage on a free mesh: the interval lengths h_k are decision variables.

The lengths may range over [h / r, r h] around the nominal h = T / N and sum to T, so a
contact's lift-off time slides continuously instead of moving one interval at a time. The
stage is the uniform one (:func:`getup.ocp.stage.stage_function` with ``free_h``) with:

- the cost sum_k h_k (...) with the accelerations (qd_(k+1) - qd_k) / h_k, and the
  torque-rate term over the spacing of the interval midpoints, hm_k = (h_k + h_(k+1)) / 2:
  w_du sum_(k < N-1) |u_(k+1) - u_k|^2 / hm_k (in the stage, so each interval also sees
  u_(k+1) and h_(k+1), and a fixed weight 1, or 0 on the last interval);
- the defect rows divided by the nominal h (the same units as the uniform stage);
- one extra row, sum_k h_k / T = 1.

At h_k = h every row and the cost equal the uniform problem's. The mesh exploits
discretisation error (its optimum lies below the uniform one), so it is meant as a warm
start, carried to a uniform grid by interpolation in its warped time (the trajectory's t).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from getup.io.names import NLINK
from getup.io.task import Task
from getup.model.params import ModelParams
from getup.ocp.layout import Block
from getup.ocp.problem import Problem
from getup.ocp.stage import Formulation, stage_function

H_RATIO = 2.0
"""Default r: each h_k within [h / r, r h]."""


def free_stage_function(model: ModelParams, task: Task, form: Formulation) -> ca.Function:
    """The free-mesh stage of one interval (SX).

    Inputs (named): those of :func:`getup.ocp.stage.stage_function` with ``free_h`` (q0,
    qd0, q1, qd1, u, [fc], h), then u_next (5,) N m and h_next (1,) s of the next interval
    and w_pair (1,), the weight (1 or 0) of the torque-rate term between the two. Outputs:
    those of the uniform stage, the cost with the torque-rate term added.

    Parameters
    ----------
    model : ModelParams
    task : Task
        Its horizon T, s (h = T / ``form.N``), and cost weights (``du`` here).
    form : Formulation

    Returns
    -------
    casadi.Function
    """
    base = stage_function(model, task, form, free_h=True)
    names = base.name_in()
    ins = [ca.SX.sym(n, base.sparsity_in(n)) for n in names]
    u_next, h_next, w_pair = ca.SX.sym("u_next", NLINK), ca.SX.sym("h_next"), ca.SX.sym("w_pair")
    out = base(**dict(zip(names, ins)))
    u, h = ins[names.index("u")], ins[names.index("h")]
    du = w_pair * task.weights.du * ca.sumsqr(u_next - u) / (0.5 * (h + h_next))
    outs = [out[k] for k in base.name_out()]
    outs[base.name_out().index("cost")] = out["cost"] + du
    return ca.Function("stage_free", [*ins, u_next, h_next, w_pair], outs,
                       [*names, "u_next", "h_next", "w_pair"], base.name_out())


class FreeMeshProblem(Problem):
    """The NLP of one free-mesh stage; the interface of :class:`Problem`.

    Parameters
    ----------
    model, task, form, jit
        As for :class:`Problem`.
    h_ratio : float
        r > 1: each h_k within [h / r, r h].

    The layout has a further block h (1, N), in units of the nominal h; the trajectory's t
    (N+1,) is the cumulative sum of the h_k.
    """

    def __init__(self, model: ModelParams, task: Task, form: Formulation, jit: bool = False,
                 h_ratio: float = H_RATIO) -> None:
        if not h_ratio > 1.0:
            raise ValueError(f"h_ratio: {h_ratio} must exceed 1")
        self.h_ratio = float(h_ratio)
        super().__init__(model, task, form, jit)

    def _blocks(self) -> list[Block]:
        return [*super()._blocks(), Block("h", 1, self.N, (self.task.T / self.N,))]

    def _stage_function(self) -> ca.Function:
        return free_stage_function(self.model, self.task, self.form)

    @staticmethod
    def recipe_for(model: ModelParams, task: Task, form: Formulation) -> str:
        """The JIT recipe name: the uniform stage's, plus the torque-rate weight.

        Parameters
        ----------
        model : ModelParams
        task : Task
        form : Formulation

        Returns
        -------
        str
        """
        return f"free {Problem.recipe_for(model, task, form)} du={task.weights.du!r}"

    def nodes(self, parts: dict) -> dict:
        """The uniform stage's node arrays, plus the interval lengths ``h`` (N,), s."""
        out = super().nodes(parts)
        out["h"] = parts["h"]
        return out

    def stage_args(self, x) -> dict:
        """The stage function's named inputs at x, with each interval's own h_k."""
        nd = self.nodes(self.layout.split(x))
        args = super().stage_args(x)
        H, U = nd["h"], nd["u"]
        args["h"] = H
        pair = np.ones((1, self.N))
        pair[0, -1] = 0.0
        if isinstance(H, np.ndarray):
            args["u_next"] = np.hstack([U[:, 1:], U[:, -1:]])
            args["h_next"] = np.hstack([H[:, 1:], H[:, -1:]])
            args["w_pair"] = pair
        else:
            args["u_next"] = ca.horzcat(U[:, 1:], U[:, -1])
            args["h_next"] = ca.horzcat(H[:, 1:], H[:, -1])
            args["w_pair"] = ca.DM(pair)
        return args

    def _extra_cost(self, x):
        return None  # the torque-rate term is in the stage

    def _extra_rows(self, x):
        """The mesh row sum_k h_k / T = 1, linear in x."""
        off = self.layout.offsets["h"]
        row = np.zeros((1, self.layout.size))
        row[0, off:off + self.N] = 1.0 / self.N  # h_k = (T / N) x_k, so d(sum h / T) / dx_k
        J = ca.DM(ca.Sparsity.dense(1, self.layout.size), row.ravel())
        J = ca.sparsify(J)
        return (ca.mtimes(J, x), J, np.ones(1), np.ones(1))

    def _bound_values(self) -> tuple[dict, dict]:
        lo, hi = super()._bound_values()
        h = self.task.T / self.N
        lo["h"], hi["h"] = np.full((1, self.N), h / self.h_ratio), np.full((1, self.N),
                                                                          h * self.h_ratio)
        return lo, hi

    def mesh(self, x: np.ndarray) -> np.ndarray:
        """Interval lengths h_k (N,), s, of a solution vector."""
        x = np.asarray(x, dtype=float).ravel()
        return self.layout.split(x)["h"].ravel()

    def trajectory(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """The uniform stage's trajectory on the free mesh's node times, plus ``h``."""
        out = super().trajectory(x)
        h = self.mesh(x)
        t = np.r_[0.0, np.cumsum(h)]
        out["t"] = t * (self.task.T / t[-1])  # exactly T at the end (sum h = T to tolerance)
        out["h"] = h
        return out

    def pack(self, q: np.ndarray, qd: np.ndarray, u: np.ndarray,
             fc: np.ndarray | None = None, t: np.ndarray | None = None) -> np.ndarray:
        """Flat x from a trajectory on this mesh; ``t`` (N+1,) gives the h_k (default
        uniform).

        Parameters
        ----------
        q, qd : ndarray, shape (N+1, 5)
            Joint angles (rad) and rates (rad/s) at the nodes.
        u : ndarray, shape (N, 5)
            Torques of the intervals, N m.
        fc : ndarray, shape (N, 5, 2), optional
            [ft, fn] at O1..O5, N (scheme A; only the columns of F are used).
        t : ndarray, shape (N+1,), optional
            Node times, s; None: the uniform grid.

        Returns
        -------
        ndarray
            The decision vector x.
        """
        h = np.full(self.N, self.task.T / self.N) if t is None else np.diff(np.asarray(t))
        return self.layout.join({**self._pack_values(q, qd, u, fc), "h": h[None, :]})
