"""The NLP of one stage (paper eq. 7) over a named layout, with exact assembled derivatives.

:class:`Problem` maps the stage function of :mod:`getup.ocp.stage` over the N intervals and
assembles ``{x, f, g}``, its bounds, the constraint Jacobian and the Lagrangian Hessian
(:mod:`getup.ocp.assembly`). Constraints are ordered stage by stage (interval k owns rows
k nc .. (k+1) nc - 1). No solver is called here.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from getup.io.names import NLINK
from getup.io.task import Task
from getup.model.params import ModelParams
from getup.ocp.assembly import Assembly
from getup.ocp.jit import compiled_recipe
from getup.ocp.layout import Block, Layout
from getup.ocp.scaling import QD_SCALE, U_SCALE
from getup.ocp.stage import Formulation, readback_function, stage_function

ROW_BLOCKS = ("defect", "foot", "law", "clear", "margin")
"""The stage's constraint blocks, in their order in g (``margin`` only with margins)."""


class Problem:
    """The NLP of one stage: layout, ``{x, f, g}``, bounds and trajectory read-back.

    Parameters
    ----------
    model : ModelParams
    task : Task
    form : Formulation
    jit : bool or 'cached'
        Compile the stage functions to C before mapping them (:mod:`getup.ocp.jit`, needs a C
        compiler): the packed stage (constraints and cost) with its reverse derivative, from
        which CasADi builds the objective gradient as without JIT, and the stage Jacobian
        and Hessian of :class:`Assembly`. The derivatives are bitwise those of the SX path.
        'cached': use the compiled functions the cache holds, the SX ones for the others
        (``compiled`` says which).
    """

    def __init__(self, model: ModelParams, task: Task, form: Formulation,
                 jit: bool = False) -> None:
        self.model, self.task, self.form, self.jit = model, task, form, jit
        N = form.N
        if N < 4:
            raise ValueError(f"N: {N} intervals is too few (at least 4)")
        self.N, self.h = N, task.T / N
        self.q_start = np.asarray(task.q_start, dtype=float)
        self.u0 = np.asarray(form.u0, dtype=float)
        self.layout = Layout(self._blocks())
        self._stage: ca.Function | None = None
        self._packed: ca.Function | None = None
        self._blocks_of_stage: dict[str, int] = {}
        self._build()

    def _blocks(self) -> list[Block]:
        """The decision-vector blocks (see :mod:`getup.ocp.layout`)."""
        N, form = self.N, self.form
        blocks = [Block("q", NLINK, N, (1.0,) * NLINK),
                  Block("qd", NLINK, N - 2, (QD_SCALE,) * NLINK),
                  Block("u", NLINK, N - 1, (U_SCALE,) * NLINK)]
        if form.forces == "A":
            nf = len(form.active_contacts)
            blocks.append(Block("fc", 2 * nf, N, (self.model.weight / 4,) * (2 * nf)))
        return blocks

    def _stage_function(self) -> ca.Function:
        """The SX stage function this problem maps."""
        return stage_function(self.model, self.task, self.form)

    @property
    def stage(self) -> ca.Function:
        """The SX stage function (:func:`getup.ocp.stage.stage_function`), built on first use."""
        if self._stage is None:
            self._stage = self._stage_function()
        return self._stage

    def recipe(self) -> str:
        """Everything the stage graph depends on, as text (a JIT recipe key)."""
        return self.recipe_for(self.model, self.task, self.form)

    @staticmethod
    def recipe_for(model: ModelParams, task: Task, form: Formulation) -> str:
        """:meth:`recipe` of the problem these would build.

        Parameters
        ----------
        model : ModelParams
        task : Task
        form : Formulation

        Returns
        -------
        str
        """
        h = task.T / form.N
        return (f"stage {model!r} {task.weights!r} {form.contact!r} h={h!r} "
                f"forces={form.forces} F={form.active_contacts} dynamic={form.dynamic} "
                f"margins={form.margins!r}")

    @classmethod
    def is_cached(cls, model: ModelParams, task: Task, form: Formulation, **kw) -> bool:
        """Whether the JIT cache holds every compiled function of this problem.

        Parameters
        ----------
        model : ModelParams
        task : Task
        form : Formulation
        **kw
            Further arguments of :meth:`recipe_for`.
        """
        from getup.ocp.jit import recipe_path

        r = cls.recipe_for(model, task, form, **kw)
        return (recipe_path(f"{r}\npacked", reverse=True).exists()
                and recipe_path(f"{r}\njac").exists() and recipe_path(f"{r}\nhess").exists())

    def packed(self) -> ca.Function:
        """The stage as ``(z) -> (c, l)``: inputs stacked, rows of :data:`ROW_BLOCKS`, cost."""
        if self._packed is None:
            names = self.stage.name_in()[:self.stage.n_in()]
            sizes = [self.stage.size1_in(n) for n in names]
            z = ca.SX.sym("z", sum(sizes))
            parts = dict(zip(names, ca.vertsplit(z, np.cumsum([0, *sizes]).tolist())))
            out = self.stage(**parts)
            keys = [k for k in ROW_BLOCKS if k in out]
            self._blocks_of_stage = {k: out[k].shape[0] for k in keys}
            self._packed = ca.Function("stage_packed", [z], [
                ca.vertcat(*[out[k] for k in keys]), out["cost"]])
        return self._packed

    def _packed_with_blocks(self) -> tuple[ca.Function, dict]:
        """:meth:`packed` and the sizes of its row blocks (arrays, for a recipe file)."""
        packed = self.packed()
        names = list(self._blocks_of_stage)
        return packed, {"blocks": np.array(names),
                        "block_rows": np.array([self._blocks_of_stage[k] for k in names])}

    def nodes(self, parts: dict) -> dict:
        """Full node / interval matrices from the layout blocks (fixed values filled in).

        Returns q (5, N+1), qd (5, N+1), u (5, N) and fc (2|F|, N) or None.
        """
        numeric = isinstance(parts["q"], np.ndarray)

        def cat(*blocks):
            if numeric:
                return np.hstack(blocks)
            return ca.horzcat(*[ca.DM(b) if isinstance(b, np.ndarray) else b for b in blocks])

        zero = np.zeros((NLINK, 1))
        q = cat(self.q_start.reshape(NLINK, 1), parts["q"])
        qd = cat(zero, parts["qd"], zero, zero)
        u = cat(self.u0.reshape(NLINK, 1), parts["u"])
        return {"q": q, "qd": qd, "u": u, "fc": parts.get("fc")}

    def stage_args(self, x) -> dict:
        """The stage's named inputs over the N intervals (columns), from x (CasADi or NumPy).

        q0, qd0, q1, qd1, u (5, N) and, for scheme A, fc (2|F|, N), in the stage's input order.
        """
        nd = self.nodes(self.layout.split(x))
        args = {"q0": nd["q"][:, :-1], "qd0": nd["qd"][:, :-1], "q1": nd["q"][:, 1:],
                "qd1": nd["qd"][:, 1:], "u": nd["u"]}
        if nd["fc"] is not None:
            args["fc"] = nd["fc"]
        return args

    def stage_inputs(self, x) -> ca.MX:
        """The stage inputs stacked, Z (nz, N): rows q0, qd0, q1, qd1, u (5 each), fc (2|F|)."""
        return ca.vertcat(*self.stage_args(x).values())

    def _extra_cost(self, x):
        """The torque-rate cost term w_du h sum_k |(u_(k+1) - u_k) / h|^2 (MX or SX), which
        couples two intervals and is quadratic: its Hessian is a constant."""
        U = self.nodes(self.layout.split(x))["u"]
        return self.h * self.task.weights.du * ca.sumsqr((U[:, 1:] - U[:, :-1]) / self.h)

    def _extra_hessian(self) -> ca.DM:
        """The constant Hessian (n, n) of :meth:`_extra_cost`, differentiated with respect to
        the u block only (the term's only variables)."""
        b = self.layout.by_name["u"]
        off, n = self.layout.offsets["u"], self.layout.size
        xu = ca.SX.sym("xu", b.size)
        xs = ca.vertcat(ca.SX(off, 1), xu, ca.SX(n - off - b.size, 1))
        grad = ca.gradient(self._extra_cost(xs), xu)  # ca.hessian's values, in half the time
        Hu = ca.Function("H", [xu], [ca.jacobian(grad, xu, {"symmetric": True})])(
            np.zeros(b.size))
        rows, cols = (np.asarray(v) for v in Hu.sparsity().get_triplet())
        return ca.DM(ca.Sparsity.triplet(n, n, (rows + off).tolist(), (cols + off).tolist()),
                     Hu.nonzeros())

    def _extra_rows(self, x):
        """Rows of g beyond the stages', or None: (g rows (MX), their constant Jacobian (DM),
        lower and upper bounds)."""
        return None

    def _selection(self) -> tuple[np.ndarray, np.ndarray]:
        """Which entry of x (or -1) and with which scale feeds each stage input, (nz, N).

        Each stage input is a fixed number or one variable times its scale (affine in x), so
        three numeric evaluations tell them apart: Z(1) - Z(0) is the scale (0 where fixed),
        and (Z(i + 1) - Z(0)) / scale - 1 the index i.
        """
        n = self.layout.size
        base = np.array(self.stage_inputs(np.zeros(n)))
        unit = np.array(self.stage_inputs(np.ones(n))) - base
        marks = np.array(self.stage_inputs(np.arange(1.0, n + 1.0))) - base
        free = unit != 0
        select = np.full(unit.shape, -1)
        select[free] = np.rint(marks[free] / unit[free]).astype(int) - 1
        return select, np.where(free, unit, 0.0)

    def _build(self) -> None:
        N = self.N
        x = ca.MX.sym("x", self.layout.size)
        Z = self.stage_inputs(x)
        packed = None
        extras = None
        if self.jit:
            packed, extras = compiled_recipe(f"{self.recipe()}\npacked",
                                             self._packed_with_blocks, reverse=True,
                                             cached_only=self.jit == "cached")
        self.compiled = {"packed": packed is not None}
        if packed is None:
            packed, extras = self._packed_with_blocks()
        self.g_blocks = {str(k): int(r) for k, r in zip(extras["blocks"], extras["block_rows"])}
        self.nc_stage = sum(self.g_blocks.values())
        c, cost = packed.map(N)(Z)
        f = ca.sum2(cost)
        H_extra = None
        if self._extra_cost(x) is not None:
            f = f + self._extra_cost(x)
            H_extra = self._extra_hessian()
        g, jac_rows = ca.vec(c), self._extra_rows(x)
        if jac_rows is not None:
            g = ca.vertcat(g, jac_rows[0])
        self.nlp = {"x": x, "f": f, "g": g}
        select, scale = self._selection()
        self.assembly = Assembly(self.packed, select, scale, self.layout.size,
                                 extra_hessian=H_extra, jit=self.jit, recipe=self.recipe())
        self.compiled.update(self.assembly.compiled)
        p = ca.MX.sym("p", 0)
        lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", g.shape[0])
        J = self.assembly.jacobian(Z)
        if jac_rows is not None:
            J = ca.vertcat(J, jac_rows[1])
        self.functions = {
            "jac_g": ca.Function("nlp_jac_g", [x, p], [g, J], ["x", "p"], ["g", "jac_g_x"]),
            "hess_lag": ca.Function("nlp_hess_l", [x, p, lam_f, lam_g],
                                    [self.assembly.hessian(Z, lam_f, lam_g[:N * self.nc_stage])],
                                    ["x", "p", "lam_f", "lam_g"], ["hess_gamma_x_x"]),
        }
        self.lbx, self.ubx = self._variable_bounds()
        lo = {"defect": 0.0, "foot": 0.0, "law": 0.0, "clear": 0.0, "margin": 0.0}
        hi = {"defect": 0.0, "foot": np.inf, "law": 0.0, "clear": np.inf, "margin": np.inf}
        lo_k = np.concatenate([np.full(r, lo[k]) for k, r in self.g_blocks.items()])
        hi_k = np.concatenate([np.full(r, hi[k]) for k, r in self.g_blocks.items()])
        self.lbg, self.ubg = np.tile(lo_k, N), np.tile(hi_k, N)
        if jac_rows is not None:
            self.lbg, self.ubg = np.r_[self.lbg, jac_rows[2]], np.r_[self.ubg, jac_rows[3]]
        self.nc = lo_k.size
        if "margin" in self.g_blocks:  # interval 0 has the start pose's fixed torques
            start = self.nc - self.g_blocks["margin"]
            self.lbg[start:self.nc] = -np.inf

    def _variable_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self._bound_values()
        return self.layout.join(lo), self.layout.join(hi)

    def _bound_values(self) -> tuple[dict, dict]:
        """Lower and upper bounds of each layout block, physical units."""
        b, N = self.task.bounds, self.N
        u_max = np.asarray(b.u_max) * (self.form.margins.torque if self.form.margins else 1.0)
        qlo = np.tile(np.asarray(b.q_min)[:, None], (1, N))
        qhi = np.tile(np.asarray(b.q_max)[:, None], (1, N))
        goal, tol = np.asarray(self.task.q_goal), self.task.goal_tol
        if self.form.margins is not None and self.form.margins.goal_box > 0:
            tol = min(tol, self.form.margins.goal_box)
        qlo[:, -1] = np.maximum(goal - tol, b.q_min)
        qhi[:, -1] = np.minimum(goal + tol, b.q_max)
        lo = {"q": qlo, "qd": np.full((5, N - 2), -b.qd_max),
              "u": -np.tile(u_max[:, None], (1, N - 1))}
        hi = {"q": qhi, "qd": np.full((5, N - 2), b.qd_max),
              "u": np.tile(u_max[:, None], (1, N - 1))}
        if "fc" in self.layout:
            rows = self.layout.by_name["fc"].rows
            flo = np.full((rows, N), -np.inf)
            flo[1::2, :] = 0.0  # fn >= 0; ft is free
            lo["fc"], hi["fc"] = flo, np.full((rows, N), np.inf)
        return lo, hi

    @property
    def n_variables(self) -> int:
        """Number of decision variables (the paper's m)."""
        return self.layout.size

    @property
    def n_constraints(self) -> int:
        """Number of constraints (rows of g)."""
        return int(self.lbg.size)

    def trajectory(self, x: np.ndarray) -> dict[str, np.ndarray]:
        """Physical trajectory of a solution vector, in run-folder layout.

        Returns t (N+1,), q and qd (N+1, 5), u (N, 5), fc (N, 5, 2) [ft, fn] and
        foot (N, 3) [ft0, fn0, u1 / fn0].
        """
        x = np.asarray(x, dtype=float).ravel()
        nd = self.nodes(self.layout.split(x))
        form = self.form
        read = readback_function(self.model, None if form.forces == "A" else form.contact,
                                 form.active_contacts, form.dynamic)
        args = {k: v for k, v in self.stage_args(x).items() if k in read.name_in()}
        args.setdefault("h", np.full((1, self.N), self.h))
        out = read.map(self.N)(**args)
        reaction = np.array(out["reaction"])
        fc = np.array(out["contact_forces"]).reshape(2, NLINK, self.N, order="F")
        fn0 = reaction[1]
        with np.errstate(divide="ignore", invalid="ignore"):
            cop = np.where(np.abs(fn0) > 1e-9, nd["u"][0] / fn0, 0.0)
        return {"t": np.linspace(0.0, self.task.T, self.N + 1), "q": nd["q"].T, "qd": nd["qd"].T,
                "u": nd["u"].T, "fc": fc.transpose(2, 1, 0),
                "foot": np.stack([reaction[0], fn0, cop], axis=1)}

    def pack(self, q: np.ndarray, qd: np.ndarray, u: np.ndarray,
             fc: np.ndarray | None = None) -> np.ndarray:
        """Flat x from a physical trajectory on this grid: q, qd (N+1, 5), u (N, 5), fc (N, 5, 2).

        Fixed entries (q_0, qd_0, qd_(N-1), qd_N, u_0) are dropped; they are not variables.

        Parameters
        ----------
        q, qd : ndarray, shape (N+1, 5)
            Joint angles (rad) and rates (rad/s) at the nodes.
        u : ndarray, shape (N, 5)
            Torques of the intervals, N m.
        fc : ndarray, shape (N, 5, 2), optional
            [ft, fn] at O1..O5, N; scheme A only (the columns of F are used), None for scheme E.

        Returns
        -------
        ndarray
            The decision vector x, scaled as the layout's blocks.
        """
        return self.layout.join(self._pack_values(q, qd, u, fc))

    def _pack_values(self, q, qd, u, fc) -> dict:
        """The layout blocks (physical units) of a trajectory on this grid."""
        N = self.N
        values = {"q": q[1:].T, "qd": qd[1:N - 1].T, "u": u[1:].T}
        if "fc" in self.layout:
            idx = [i - 1 for i in self.form.active_contacts]
            values["fc"] = fc[:, idx, :].reshape(N, -1).T
        return values
