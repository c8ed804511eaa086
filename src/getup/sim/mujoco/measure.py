"""What a MuJoCo step measures, from the model's sensors: the ground's force on the sole and
on each contact point, the sole's centre of pressure, the ankle's force sensor.

Forces are the ground's on the body, in SPEC's frame: ft along x (MuJoCo's x), fn along y
(MuJoCo's z). MuJoCo's ``contact`` sensors (``reduce="netforce"``) give each geom's net
force in the world frame, the sole's with its torque about the point they report.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from getup.io.names import NLINK
from getup.sim.mujoco.mjcf import FOOT_JOINTS, JOINTS


@dataclass
class Index:
    """Addresses in a compiled model (:func:`getup.sim.mujoco.mjcf.build_mjcf`).

    Attributes
    ----------
    foot_qpos, foot_qvel : ndarray (3,)
        The foot's [x, z, pitch] in qpos and qvel.
    joint_qpos, joint_qvel : ndarray (5,)
        q_1..q_5 in qpos and qvel.
    sole : int
        sensordata address of the sole's force (3), torque (3) and point (3).
    points : ndarray (5,)
        sensordata addresses of the contact geoms' forces (3 each).
    ankle_site, ankle : int
        The ankle site's id and its force sensor's address.
    """

    foot_qpos: np.ndarray
    foot_qvel: np.ndarray
    joint_qpos: np.ndarray
    joint_qvel: np.ndarray
    sole: int
    points: np.ndarray
    ankle_site: int
    ankle: int


def index(model) -> Index:
    """The :class:`Index` of a compiled model."""
    import mujoco

    def adr(name: str) -> int:
        return int(model.sensor_adr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR,
                                                      name)])

    jid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in FOOT_JOINTS + JOINTS]
    qpos = np.array([model.jnt_qposadr[j] for j in jid])
    qvel = np.array([model.jnt_dofadr[j] for j in jid])
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_SENSOR, i)
             for i in range(model.nsensor)]
    points = [adr(n) for n in names if n and (n.startswith("point") or n.startswith("link"))]
    if len(points) != NLINK:
        raise ValueError(f"the model has {len(points)} contact-geom sensors, not {NLINK}")
    return Index(foot_qpos=qpos[:3], foot_qvel=qvel[:3], joint_qpos=qpos[3:],
                 joint_qvel=qvel[3:], sole=adr("sole"), points=np.array(points),
                 ankle_site=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "ankle"),
                 ankle=adr("ankle_force"))


def read(data, idx: Index) -> tuple[np.ndarray, float, np.ndarray, np.ndarray]:
    """The forces of the last step (MuJoCo's sensors, evaluated at its start).

    Returns
    -------
    sole : ndarray (2,)
        (ft0, fn0), the ground's force on the sole, N.
    moment : float
        The sole's contact moment about the world origin, about SPEC's z (N m,
        counter-clockwise positive): x_cop fn0 for a centre of pressure x_cop on the ground.
    points : ndarray (5, 2)
        [ft, fn] on contact point i's geom (``points``: the sphere at O_i; ``capsules``:
        link i's capsule), N.
    ankle : ndarray (2,)
        The foot's force on the shank (ft, fn), N, in the world frame.
    """
    sd = data.sensordata
    f, tau, p = sd[idx.sole:idx.sole + 3], sd[idx.sole + 3:idx.sole + 6], \
        sd[idx.sole + 6:idx.sole + 9]
    # about MuJoCo's -y (SPEC's counter-clockwise): -(tau_y + (p x f)_y)
    moment = -(tau[1] + p[2] * f[0] - p[0] * f[2])
    pts = sd[idx.points[:, None] + np.array([0, 2])]
    fa = data.site_xmat[idx.ankle_site].reshape(3, 3) @ sd[idx.ankle:idx.ankle + 3]
    return np.array([f[0], f[2]]), float(moment), pts, np.array([fa[0], fa[2]])


def centre_of_pressure(sole: np.ndarray, moment: float, foot_pose: np.ndarray) -> float:
    """The sole's measured centre of pressure, m along the sole from below the ankle
    (positive towards the toe), or nan when the sole carries nothing.

    Parameters
    ----------
    sole : ndarray (2,)
        (ft0, fn0), N.
    moment : float
        The sole's moment about the world origin, N m (:func:`read`).
    foot_pose : ndarray (3,)
        [x m, z m, pitch rad] of the sole frame.
    """
    if not sole[1] > 1e-9:
        return float("nan")
    return float((moment / sole[1] - foot_pose[0]) / np.cos(foot_pose[2]))
