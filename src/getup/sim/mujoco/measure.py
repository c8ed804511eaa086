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
    gather : ndarray (22,)
        sensordata indices read each step: the sole's 9, (x, z) of each point's force,
        the ankle's 3.
    """

    foot_qpos: np.ndarray
    foot_qvel: np.ndarray
    joint_qpos: np.ndarray
    joint_qvel: np.ndarray
    sole: int
    points: np.ndarray
    ankle_site: int
    ankle: int
    gather: np.ndarray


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
    sole, ankle = adr("sole"), adr("ankle_force")
    gather = np.r_[sole + np.arange(9), (np.array(points)[:, None] + [0, 2]).ravel(),
                   ankle + np.arange(3)]
    return Index(foot_qpos=qpos[:3], foot_qvel=qvel[:3], joint_qpos=qpos[3:],
                 joint_qvel=qvel[3:], sole=sole, points=np.array(points),
                 ankle_site=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "ankle"),
                 ankle=ankle, gather=gather)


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
    v = data.sensordata[idx.gather]
    fx, fz, tau_y, px, pz = v[0], v[2], v[4], v[6], v[8]
    # about MuJoCo's -y (SPEC's counter-clockwise): -(tau_y + (p x f)_y)
    moment = -(tau_y + pz * fx - px * fz)
    fa = data.site_xmat[idx.ankle_site].reshape(3, 3) @ v[19:22]
    return v[[0, 2]], float(moment), v[9:19].reshape(NLINK, 2), fa[[0, 2]]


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
