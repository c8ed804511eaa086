"""The MuJoCo plant: :class:`MjPlant` (a compiled MJCF, its settle phase and one control
period), :func:`plant_for` (a loaded run's, perturbed) and :func:`replay` (MuJoCo alone).

Before t = 0 the body settles for ``settings.settle`` seconds with its joints locked at
the start pose (the ``lock<j>`` equality constraints of :mod:`getup.sim.mujoco.mjcf`), the
foot free, then ``settings.settle_free`` seconds with the joints free under the plan's first
torques: the start is a rest state on MuJoCo's floor under them (the locked pose leans on
the law's millimetres: a lying foot hangs). Then MuJoCo's solver warm start is cleared,
so that ``mj_qpos[0]``, ``mj_qvel[0]`` and ``u`` replay the run exactly (:func:`replay`).
A control period holds its torque over ``substeps`` MuJoCo steps and measures the contact
forces and the ankle's force sensor (their means over the sub-steps).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from getup.io.names import NLINK
from getup.sim.mujoco import measure
from getup.sim.mujoco.mjcf import build_mjcf, compile_mjcf
from getup.sim.mujoco.settings import MujocoSettings
from getup.sim.perturb import perturbed

FEEDS = {"sole": lambda m: m.sole, "ankle": lambda m: m.ankle, "none": lambda m: None}
"""The foot reaction of :data:`getup.sim.mujoco.sensors.FOOT_FEEDS` from a period's
:class:`Measured`."""


class MjPlant:
    """A compiled MJCF, its data and what a control period measures.

    Parameters
    ----------
    xml : str
        The MJCF.
    dt : float
        Control period, s.
    settings : MujocoSettings
    """

    def __init__(self, xml: str, dt: float, settings: MujocoSettings) -> None:
        import mujoco

        self.mj = mujoco
        self.xml, self.settings = xml, settings
        self.model = compile_mjcf(xml)
        self.n = settings.substeps(dt)
        self.model.opt.timestep = dt / self.n
        self.data = mujoco.MjData(self.model)
        self.idx = measure.index(self.model)
        self._warn = (mujoco.mjtWarning.mjWARN_BADQACC, mujoco.mjtWarning.mjWARN_BADQPOS,
                      mujoco.mjtWarning.mjWARN_BADQVEL)
        self._warn_idx = np.array([int(w) for w in self._warn])

    @property
    def timestep(self) -> float:
        """MuJoCo's step, s (dt / substeps)."""
        return float(self.model.opt.timestep)

    def state(self) -> np.ndarray:
        """The joints' state [q rad, qd rad/s] (10,) (the ankle's encoder as q_1)."""
        d, i = self.data, self.idx
        return np.concatenate((d.qpos[i.joint_qpos], d.qvel[i.joint_qvel]))

    def observed(self, joint_state: str) -> np.ndarray:
        """The state given to a controller (:data:`getup.sim.mujoco.sensors.JOINT_STATES`)."""
        x = self.state()
        if joint_state == "ground":
            d, i = self.data, self.idx
            x[0] += d.qpos[i.foot_qpos[2]]
            x[5] += d.qvel[i.foot_qvel[2]]
        return x

    def pose(self) -> np.ndarray:
        """The sole frame's [x m, z m, pitch rad]."""
        return self.data.qpos[self.idx.foot_qpos].copy()

    def settle(self, q_start: np.ndarray, duration: float, u0: np.ndarray | None = None,
               free: float = 0.0) -> dict:
        """Rest the body on the floor with its joints locked at q_start, then ``free`` s
        with the joints free under the torques u0; then release (t = 0).

        Parameters
        ----------
        q_start : ndarray (5,)
            The plan's start pose, rad.
        duration : float
            Seconds with the joints locked.
        u0 : ndarray (5,) or None
            The torques held while free, N m (None: zero).
        free : float
            Seconds with the joints free.

        Returns
        -------
        dict
            ``duration`` and ``free`` s, the largest |qvel| at the end (``rate``, rad/s or
            m/s) and the joints' largest shift from q_start (``shift``, rad).
        """
        m, d = self.model, self.data
        self.mj.mj_resetDataKeyframe(m, d, 0)
        d.qpos[self.idx.joint_qpos] = q_start
        d.eq_active[:] = 1
        self._run(duration)
        d.eq_active[:] = 0
        d.ctrl[:] = 0.0 if u0 is None else u0
        self._run(free)
        d.ctrl[:] = 0.0
        rate = float(np.max(np.abs(d.qvel))) if duration + free > 0 else 0.0
        shift = float(np.max(np.abs(d.qpos[self.idx.joint_qpos] - q_start)))
        self.release()
        return {"duration": float(duration), "free": float(free), "rate": rate, "shift": shift}

    def _run(self, seconds: float) -> None:
        """MuJoCo steps over ``seconds`` with the controls and constraints as they are."""
        for _ in range(round(seconds / self.timestep)):
            self.mj.mj_step(self.model, self.data)

    def release(self) -> None:
        """Start a replayable run: time 0, no solver warm start, no warnings counted."""
        d = self.data
        d.time = 0.0
        d.qacc_warmstart[:] = 0.0
        for w in self._warn:
            d.warning[w].number = 0

    def period(self, u: np.ndarray) -> Measured:
        """Hold u over one control period; what it measured (means over its sub-steps)."""
        m, d = self.model, self.data
        d.ctrl[:] = u
        sole, moment = np.zeros(2), 0.0
        points, ankle = np.zeros((NLINK, 2)), np.zeros(2)
        for _ in range(self.n):
            self.mj.mj_step(m, d)
            s, mo, p, a = measure.read(d, self.idx)
            sole += s
            moment += mo
            points += p
            ankle += a
        sole, moment, points, ankle = (v / self.n for v in (sole, moment, points, ankle))
        xp = measure.centre_of_pressure(sole, moment, self.pose())
        why = None
        if np.any(d.warning.number[self._warn_idx] > 0):
            why = next(f"MuJoCo warning {w.name}" for w in self._warn if d.warning[w].number)
        return Measured(sole, xp, points, ankle, why)


@dataclass
class Measured:
    """What one control period measured (means over its sub-steps).

    Attributes
    ----------
    sole : ndarray (2,)
        (ft0, fn0), the ground's force on the sole, N.
    xp : float
        The sole's measured centre of pressure, m (nan when it carries nothing).
    points : ndarray (5, 2)
        [ft, fn] on O1..O5, N.
    ankle : ndarray (2,)
        The force the foot exerts on the shank, N (the ankle's force sensor).
    warning : str or None
        MuJoCo's instability warning, if one was raised.
    """

    sole: np.ndarray
    xp: float
    points: np.ndarray
    ankle: np.ndarray
    warning: str | None


def plant_for(setting, perturbation: dict | None, settings: MujocoSettings
              ) -> tuple[MjPlant, tuple]:
    """The MuJoCo plant of a loaded run (``Setting``), perturbed as a Monte-Carlo sample.

    Returns
    -------
    plant : MjPlant
    law : (ModelParams, ContactParams, MujocoSettings)
        The plant's body, law and settings (its stiffness scale applied).
    """
    model_p, cp_p = perturbed(setting.model, setting.contact, "nominal", perturbation)
    scale = float((perturbation or {}).get("kappa_scale", 1.0))
    s = dataclasses.replace(settings, stiffness_scale=settings.stiffness_scale * scale)
    xml = build_mjcf(model_p, cp_p, tuple(setting.ref.q[0]), s)
    return MjPlant(xml, setting.dt, s), (model_p, cp_p, s)


def replay(xml: str, qpos0: np.ndarray, qvel0: np.ndarray, u: np.ndarray, dt: float,
           substeps: int, kick: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo alone: the states of a recorded simulation from its model.xml, initial state
    and torques (each held over ``substeps`` steps of dt / substeps).

    Parameters
    ----------
    xml : str
        The folder's model.xml.
    qpos0, qvel0 : ndarray (nq,), (nv,)
        ``mj_qpos[0]``, ``mj_qvel[0]``.
    u : ndarray (M, 5)
        The applied torques, N m.
    dt : float
        Control period, s.
    substeps : int
    kick : dict, optional
        The simulation's kick ({t, dqd}), added to the joint rates as the loop did.

    Returns
    -------
    qpos, qvel : ndarray (M + 1, nq), (M + 1, nv)
    """
    import mujoco

    m = mujoco.MjModel.from_xml_string(xml)
    m.opt.timestep = dt / substeps
    d = mujoco.MjData(m)
    d.qpos[:], d.qvel[:] = qpos0, qvel0
    idx = measure.index(m)
    kick_k = None if kick is None else int(np.ceil(kick["t"] / dt - 1e-9))
    qpos, qvel = [d.qpos.copy()], [d.qvel.copy()]
    for k, uk in enumerate(np.asarray(u)):
        if k == kick_k:
            d.qvel[idx.joint_qvel] += np.asarray(kick["dqd"], dtype=float)
        d.ctrl[:] = uk
        for _ in range(substeps):
            mujoco.mj_step(m, d)
        qpos.append(d.qpos.copy())
        qvel.append(d.qvel.copy())
    return np.array(qpos), np.array(qvel)
