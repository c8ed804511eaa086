"""The simulated plant: the 5-link body on its welded foot, all five contact points live.

State x = (q, qd) (10,), rad and rad/s; input u (5,) N m, held over a step of length dt.
The body's masses and inertias and the contact law are a parameter vector p (14,) laid out
as :class:`Param` names it (m (5) kg, I (5) kg m^2, kappa N/m, f0 N, xdot_hat m/s, mu), so
that one compiled step serves every perturbed sample of a Monte Carlo (the equations are
linear in m and I for fixed link geometry, which is how they are assembled from getup's own
model code, see :func:`_residual_terms`).

The integrator is a fixed-step L-stable collocation method on the accelerations:
``euler`` (implicit Euler, order 1) or ``radau2`` (2-stage Radau IIA, order 3). Both are
stiffly accurate, so x_(k+1) is the last stage. The stage equations are solved by CasADi's
``newton`` rootfinder (QR linear solves) inside one Function compiled to C with
:func:`getup.ocp.jit.compiled`. Per step the plant also returns the foot reaction (ft0, fn0)
from whole-body momentum with all five contact forces, at the end of the step.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import casadi as ca
import numpy as np

from getup.io.names import NLINK
from getup.model.contact import contact_forces, generalized_force_abs
from getup.model.dynamics import compressed_residual, rcumsum
from getup.model.foot import momentum_rate
from getup.model.params import ContactParams, ModelParams
from getup.ocp.jit import compiled
from getup.sim.fastcall import FastCall

NX = 2 * NLINK
ALL = (1, 2, 3, 4, 5)


class Param:
    """Where each quantity sits in the plant's parameter vector p (SI units).

    ============  ===========  =====================================================
    name          entries      quantity
    ============  ===========  =====================================================
    ``M``         ``p[0:5]``   link masses m_1..m_5, kg
    ``INERTIA``   ``p[5:10]``  link inertias I_1..I_5 about their centres of mass, kg m^2
    ``KAPPA``     ``p[10]``    the law's stiffness kappa (as the gap y -> -inf), N/m
    ``F0``        ``p[11]``    the law's normal force at zero gap f0, N
    ``XDOT_HAT``  ``p[12]``    the law's reference sliding velocity xdot_hat, m/s
    ``MU``        ``p[13]``    the law's friction coefficient mu
    ``DT``        ``p[14]``    the step, s (only in the compiled step's p (15,))
    ============  ===========  =====================================================

    ``SIZE`` (14) is the length of the body-and-law part, what :func:`param_vector`
    returns and what a perturbed sample passes to :meth:`Plant.step`.
    """

    M = slice(0, NLINK)
    INERTIA = slice(NLINK, 2 * NLINK)
    KAPPA = 2 * NLINK
    F0 = 2 * NLINK + 1
    XDOT_HAT = 2 * NLINK + 2
    MU = 2 * NLINK + 3
    SIZE = 2 * NLINK + 4
    DT = SIZE


NP = Param.SIZE
"""Length of the parameter vector without the step (``Param.SIZE``)."""

TABLEAUX = {
    "euler": (np.array([[1.0]]), np.array([1.0])),
    "radau2": (np.array([[5.0 / 12.0, -1.0 / 12.0], [0.75, 0.25]]), np.array([1.0 / 3.0, 1.0])),
}
"""Butcher matrices A and nodes c of the collocation schemes (both stiffly accurate)."""


def param_vector(model: ModelParams, cp: ContactParams) -> np.ndarray:
    """The plant's parameter vector p (14,) of a body and a law, laid out as :class:`Param`.

    Parameters
    ----------
    model : ModelParams
        Gives m (kg) and I (kg m^2) of the five links.
    cp : ContactParams
        Gives kappa (N/m), f0 (N), xdot_hat (m/s) and mu.
    """
    return np.array([*model.m, *model.I, cp.kappa, cp.f0, cp.xdot_hat, cp.mu], dtype=float)


def sharp(cp: ContactParams) -> ContactParams:
    """The sharper contact law of ``--contact sharp``: kappa x 4, xdot_hat / 2."""
    return dataclasses.replace(cp, kappa=4.0 * cp.kappa, xdot_hat=0.5 * cp.xdot_hat)


def _residual_terms(model: ModelParams, p: ca.SX, q: ca.SX, qd: ca.SX, qdd: ca.SX):
    """Equations of motion without the torques, foot reaction and contact forces.

    Parameters
    ----------
    model : ModelParams
        Link geometry a, c, h0 and g (its masses and inertias are replaced by p).
    p : SX (14,)
        Parameter vector (:class:`Param`).
    q, qd, qdd : SX (5, 1)
        Joint angles (rad), rates (rad/s), accelerations (rad/s^2).

    Returns
    -------
    res : SX (5, 1)
        B qdd + C qd + G - Q_contact, N m (the torques u are what it must equal).
    reaction : SX (2, 1)
        (ft0, fn0), N.
    forces : SX (2, 5)
        [ft; fn] at O1..O5, N.
    """
    m, inertia = p[Param.M], p[Param.INERTIA]
    cp = ContactParams(kappa=p[Param.KAPPA], f0=p[Param.F0], xdot_hat=p[Param.XDOT_HAT],
                       mu=p[Param.MU])
    f = contact_forces(model, cp, q, qd, ALL)
    zero = ca.SX.zeros(NLINK, 1)
    res = rcumsum(inertia * ca.cumsum(qdd) - generalized_force_abs(model, q, f))
    momentum = ca.SX.zeros(2, 1)
    for link in range(NLINK):
        unit = dataclasses.replace(model, m=tuple(float(i == link) for i in range(NLINK)),
                                   I=(0.0,) * NLINK)
        res = res + m[link] * compressed_residual(unit, q, qd, qdd, zero)
        momentum = momentum + m[link] * momentum_rate(unit, q, qd, qdd)
    total = ca.vertcat(ca.sum2(f[0, :]), ca.sum2(f[1, :]))
    reaction = momentum + ca.vertcat(0.0, model.g * ca.sum1(m)) - total
    return res, reaction, f


@dataclass
class StepFunctions:
    """The compiled functions of one integrator and step.

    Attributes
    ----------
    step : casadi.Function
        ``(x0 (10), u (5), p (15), z0 (5 s)) -> (x1 (10), z (5 s), out (14), res (1))``
        with p = (parameter vector (14), step dt s) (:class:`Param`, ``Param.DT``):
        the next state, the stage accelerations (the next call's guess, rad/s^2), out =
        [ft0, fn0, ft_1..5, fn_1..5] at the end of the step (N) and the final residual
        norm (N m). s is the number of stages.
    lin : casadi.Function
        ``(x0, u, p, z0) -> (x1, z, out, res, A (10, 10), B (10, 5), Fx (2, 10),
        Fu (2, 5))``: the step and its Jacobians by the implicit-function theorem: with the
        stage residual R(z, x0, u) = 0, dz/dx0 = -R_z^-1 R_x0, dz/du = -R_z^-1 R_u, so
        A = dx1/dx0 = X_x0 + X_z dz/dx0, B = X_z dz/du, and the foot reaction's
        Fx = d(ft0, fn0)/dx0, Fu = d(ft0, fn0)/du likewise.
    """

    step: ca.Function
    lin: ca.Function


def build_functions(model: ModelParams, method: str = "radau2",
                    jit: bool = True) -> StepFunctions:
    """Build (and compile, with ``jit``) the step and its partial derivatives.

    Parameters
    ----------
    model : ModelParams
        Link geometry; masses and inertias come from p at run time.
    method : {'euler', 'radau2'}
    jit : bool
        Compile to C through :func:`getup.ocp.jit.compiled` (cached on disk).
    """
    if method not in TABLEAUX:
        raise ValueError(f"integrator: {method!r} is not one of {', '.join(TABLEAUX)}")
    a, _ = TABLEAUX[method]
    s = a.shape[0]
    x0, u, p = ca.SX.sym("x0", NX), ca.SX.sym("u", NLINK), ca.SX.sym("p", NP + 1)
    dt = p[Param.DT]  # the step is the last parameter, so sub-steps need no other function
    z = ca.SX.sym("z", NLINK * s)
    q0, v0 = x0[:NLINK], x0[NLINK:]
    acc = [z[i * NLINK:(i + 1) * NLINK] for i in range(s)]
    vel = [v0 + dt * sum(a[i, j] * acc[j] for j in range(s)) for i in range(s)]
    pos = [q0 + dt * sum(a[i, j] * vel[j] for j in range(s)) for i in range(s)]
    res, last = [], None
    for i in range(s):
        r_i, reaction, f = _residual_terms(model, p[:NP], pos[i], vel[i], acc[i])
        res.append(r_i - u)
        last = (reaction, f)
    R = ca.vertcat(*res)
    x1 = ca.vertcat(pos[-1], vel[-1])
    out = ca.vertcat(last[0], ca.vec(last[1].T))  # ft0, fn0, ft_1..5, fn_1..5
    R, x1, out = ca.cse(R), ca.cse(x1), ca.cse(out)
    g = ca.Function("g", [z, x0, u, p], [R])
    rf = ca.rootfinder("rf", "fast_newton", g, {"abstol": 1e-9, "abstolStep": 1e-12,
                                                "max_iter": 25, "error_on_fail": False})
    parts = ca.Function("parts", [z, x0, u, p],
                        [x1, out, ca.norm_inf(R)]
                        + [ca.densify(ca.jacobian(e, v)) for e, v in
                           ((R, z), (R, x0), (R, u), (x1, z), (x1, x0), (out[:2], z),
                            (out[:2], x0))])
    xs, us, ps, zs = (ca.MX.sym(n, k) for n, k in
                      (("x0", NX), ("u", NLINK), ("p", NP + 1), ("z0", NLINK * s)))
    zsol = rf(zs, xs, us, ps)
    x1m, outm, resm, Rz, Rx0, Ru, Xz, Xx0, Oz, Ox0 = parts(zsol, xs, us, ps)
    step = ca.Function(f"plant_step_{method}", [xs, us, ps, zs],
                       [ca.densify(e) for e in (x1m, zsol, outm, resm)],
                       ["x0", "u", "p", "z0"], ["x1", "z", "out", "res"])
    sens = -ca.solve(Rz, ca.horzcat(Rx0, Ru), "qr")  # implicit-function theorem
    dz_dx, dz_du = sens[:, :NX], sens[:, NX:]
    lin = ca.Function(f"plant_lin_{method}", [xs, us, ps, zs],
                      [ca.densify(e) for e in (x1m, zsol, outm, resm, Xx0 + Xz @ dz_dx,
                                               Xz @ dz_du, Ox0 + Oz @ dz_dx, Oz @ dz_du)],
                      ["x0", "u", "p", "z0"], ["x1", "z", "out", "res", "A", "B", "Fx", "Fu"])
    if jit:
        step, lin = compiled(step), compiled(lin)
    return StepFunctions(step=step, lin=lin)


def rest_function(model: ModelParams) -> ca.Function:
    """``rest(q0 (5), u (5), p (14)) -> q (5)``: the pose at rest (qd = 0) nearest q0 where
    the torques u hold the body on the contact law of p (Newton, CasADi's ``newton``).

    A trajectory starts from a pose balanced under the nominal law; under another stiffness or
    body the same pose is not at rest (its penetrations carry other forces), so a
    simulation of a perturbed plant starts from this pose instead: the body lying still on
    the floor before the motion starts.
    """
    q, u, p = ca.SX.sym("q", NLINK), ca.SX.sym("u", NLINK), ca.SX.sym("p", NP)
    zero = ca.SX.zeros(NLINK, 1)
    res, _, _ = _residual_terms(model, p, q, zero, zero)
    g = ca.Function("g", [q, u, p], [res - u])
    return ca.rootfinder("rest", "newton", g, {"error_on_fail": False, "max_iter": 50,
                                                 "abstol": 1e-9})


@dataclass
class StepResult:
    """One step of the plant.

    Attributes
    ----------
    x1 : ndarray (10,)
        Next state (q rad, qd rad/s).
    z : ndarray (5 s,)
        Stage accelerations, rad/s^2.
    reaction : ndarray (2,)
        Foot reaction (ft0, fn0) at the end of the step, N.
    fc : ndarray (5, 2)
        [ft, fn] at O1..O5, N.
    residual : float
        Infinity norm of the stage residual after Newton, N m.
    """

    x1: np.ndarray
    z: np.ndarray
    reaction: np.ndarray
    fc: np.ndarray
    residual: float


class Plant:
    """A fixed-step simulation of the body (the run's, or a perturbed one).

    Parameters
    ----------
    model : ModelParams
        The body (its m and I are the defaults of p).
    cp : ContactParams
        The contact law at all five points.
    dt : float
        Step, s.
    method : {'euler', 'radau2'}
        Integrator.
    functions : StepFunctions, optional
        Already built functions of the same geometry, step and method (shared by samples).
    """

    def __init__(self, model: ModelParams, cp: ContactParams, dt: float,
                 method: str = "radau2", functions: StepFunctions | None = None,
                 jit: bool = True) -> None:
        self.model, self.cp, self.dt, self.method = model, cp, float(dt), method
        self.fun = functions or build_functions(model, method, jit=jit)
        self.stages = TABLEAUX[method][0].shape[0]
        self.p = np.r_[param_vector(model, cp), self.dt]
        self.substeps = 0
        self._step = FastCall(self.fun.step)
        self._lin = FastCall(self.fun.lin)

    def guess(self) -> np.ndarray:
        """A zero initial guess of the stage accelerations (5 s,)."""
        return np.zeros(NLINK * self.stages)

    def params(self, p: np.ndarray | None = None) -> np.ndarray:
        """The parameter vector with this plant's step appended (15,): ``p`` (:class:`Param`)
        or, None, the plant's own."""
        return self.p if p is None else np.r_[p[:NP], self.dt]

    def step(self, x0: np.ndarray, u: np.ndarray, z0: np.ndarray,
             p: np.ndarray | None = None) -> StepResult:
        """Advance by one step from x0 with torque u (zero-order hold); z0 the Newton guess.

        ``p`` (14,) replaces the plant's parameters (a perturbed body). Should Newton not
        converge (residual above 1e-6 N m, e.g. at a hard impact), the step is retried as
        2, 4, ... 16 sub-steps with the same torque; ``substeps`` counts such steps.

        Parameters
        ----------
        x0 : ndarray, shape (10,)
            State [q (rad), qd (rad/s)].
        u : ndarray, shape (5,)
            Joint torques, N m.
        z0 : ndarray, shape (5 s,)
            Guess of the stage accelerations, rad/s^2 (the last step's ``z``).
        p : ndarray, shape (14,), optional
            Parameter vector (:class:`Param`); None: the plant's own.

        Returns
        -------
        StepResult
        """
        pv = self.params(p)
        for n in (1, 2, 4, 8, 16):
            pv[Param.DT] = self.dt / n
            x, z = x0, z0
            for _ in range(n):
                x1, zs, out, res = self._step(x, u, pv, z)
                x, z = x1.copy(), zs.copy()
                if not res[0] <= 1e-6:
                    break
            if res[0] <= 1e-6:
                break
        if n > 1:
            self.substeps += 1
        pv[Param.DT] = self.dt
        return StepResult(x, z, out[:2].copy(), out[2:].reshape(2, NLINK).T.copy(),
                          float(res[0]))

    def linearise(self, x0: np.ndarray, u: np.ndarray, z0: np.ndarray,
                  p: np.ndarray | None = None) -> tuple[StepResult, np.ndarray, np.ndarray,
                                                        np.ndarray, np.ndarray]:
        """One step and its Jacobians, by the implicit-function theorem (see StepFunctions).

        Parameters
        ----------
        x0 : ndarray, shape (10,)
            State [q (rad), qd (rad/s)].
        u : ndarray, shape (5,)
            Joint torques, N m.
        z0 : ndarray, shape (5 s,)
            Guess of the stage accelerations, rad/s^2.
        p : ndarray, shape (14,), optional
            Parameter vector (:class:`Param`); None: the plant's own.

        Returns
        -------
        step : StepResult
        A : ndarray (10, 10)
            d x1 / d x0.
        B : ndarray (10, 5)
            d x1 / d u, per N m.
        Fx : ndarray (2, 10)
            d (ft0, fn0) / d x0.
        Fu : ndarray (2, 5)
            d (ft0, fn0) / d u, N / (N m).
        """
        x1, z, out, res = self._lin(x0, u, self.params(p), z0)[:4]
        st = StepResult(x1.copy(), z.copy(), out[:2].copy(), out[2:].reshape(2, NLINK).T.copy(),
                        float(res[0]))
        return (st, *(self._lin.out(i) for i in range(4, 8)))
