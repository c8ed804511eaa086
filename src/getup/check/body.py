"""The humanoid as a Pinocchio model, built from the run's ``summary["model"]`` alone.

A planar chain of five revolute joints about z, in the world frame of docs/conventions.md
(x along the ground, y up, z out of the plane): joint 1 at the ankle O0 = (0, h0, 0), joint j + 1 at
(a_j, 0, 0) in joint j's frame, so the joint angles are the relative angles q_j
(theta_i = q_1 + ... + q_i). Link i has mass m_i, its centre of mass at a_i - c_i from its
proximal joint along the link (c_i is measured from the DISTAL joint O_i), and the
centroidal inertia I_i about z. Frame ``O<i>`` is the distal end O_i of link i (O5 the
hand), where contact force i acts. Gravity is (0, -g, 0).

Pinocchio's RNEA with external forces gives

    tau = B(q) qdd + C(q, qd) qd + G(q) - sum_i J_i(q)^T fc_i,

and the spatial force of joint 1 (``data.f[1]``, the force link 1 receives from its parent
through the ankle) is, in the world frame, the foot reaction (ft0, fn0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from getup.check.summary import NLINK, Body

WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
"""Velocities of the contact points in world axes, at the points themselves."""


def build_model(body: Body) -> tuple[pin.Model, list[int]]:
    """The Pinocchio model of ``body`` and the frame ids of O1..O5.

    Parameters
    ----------
    body : Body
        Lengths (m), COM distances from the distal joint (m), masses (kg), inertias
        (kg m^2), ankle height h0 (m) and gravity g (m/s^2).

    Returns
    -------
    model : pinocchio.Model
        nq = nv = 5, joints ``j1`` .. ``j5`` of type RZ.
    frames : list of 5 int
        Ids of the operational frames ``O1`` .. ``O5``.
    """
    model = pin.Model()
    model.gravity = pin.Motion(np.array([0.0, -body.g, 0.0]), np.zeros(3))
    parent, placement = 0, pin.SE3(np.eye(3), np.array([0.0, body.h0, 0.0]))
    frames = []
    for i in range(NLINK):
        joint = model.addJoint(parent, pin.JointModelRZ(), placement, f"j{i + 1}")
        com = np.array([body.a[i] - body.c[i], 0.0, 0.0])
        # Planar motion about z: only I_zz matters; the other axes get the same value.
        inertia = pin.Inertia(body.m[i], com, np.diag([body.I[i]] * 3))
        model.appendBodyToJoint(joint, inertia, pin.SE3.Identity())
        tip = pin.SE3(np.eye(3), np.array([body.a[i], 0.0, 0.0]))
        frames.append(model.addFrame(pin.Frame(f"O{i + 1}", joint, tip, pin.FrameType.OP_FRAME)))
        parent, placement = joint, tip
    return model, frames


@dataclass(frozen=True)
class Evaluation:
    """Pinocchio's view of a trajectory at K states.

    Attributes
    ----------
    tau : ndarray (K, 5)
        Joint torques RNEA needs, N m: B qdd + C qd + G - sum J^T fc (qd = qdd = 0 for the
        pseudo-static dynamics: G - sum J^T fc).
    reaction : ndarray (K, 2)
        (ft0, fn0): the force link 1 receives through joint 1, world frame, N.
    points : ndarray (K, 6, 2)
        O0..O5 in the world frame, m.
    velocity : ndarray (K, 5, 2)
        Velocities of O1..O5, world frame, m/s.
    """

    tau: np.ndarray
    reaction: np.ndarray
    points: np.ndarray
    velocity: np.ndarray


class PinocchioBody:
    """Inverse dynamics and contact-point kinematics of :class:`Body` with Pinocchio.

    Parameters
    ----------
    body : Body
    """

    def __init__(self, body: Body) -> None:
        self.body = body
        self.model, self.frames = build_model(body)
        self.data = self.model.createData()

    def _kinematics(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """O0..O5 (6, 2) and the velocities of O1..O5 (5, 2) at one state (data updated)."""
        model, data = self.model, self.data
        pin.forwardKinematics(model, data, q, qd)
        pin.updateFramePlacements(model, data)
        pts = np.empty((NLINK + 1, 2))
        pts[0] = data.oMi[1].translation[:2]
        vel = np.empty((NLINK, 2))
        for i, fid in enumerate(self.frames):
            pts[i + 1] = data.oMf[fid].translation[:2]
            vel[i] = pin.getFrameVelocity(model, data, fid, WORLD).linear[:2]
        return pts, vel

    def _external(self, fc: np.ndarray) -> list[pin.Force]:
        """Forces on the joints' bodies, each in its joint's frame, from fc (5, 2) at O1..O5.

        Force i (world axes, N) acts at frame O_i of link i; ``data.oMf`` must be current.
        """
        fext = [pin.Force.Zero() for _ in range(self.model.njoints)]
        for i, fid in enumerate(self.frames):
            frame = self.model.frames[fid]
            R = self.data.oMf[fid].rotation
            at_point = pin.Force(R.T @ np.array([fc[i, 0], fc[i, 1], 0.0]), np.zeros(3))
            fext[frame.parentJoint] += frame.placement.act(at_point)
        return fext

    def evaluate(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray | None,
                 fc: np.ndarray) -> Evaluation:
        """Inverse dynamics, foot reaction and contact points at K states.

        Parameters
        ----------
        q, qd : ndarray (K, 5)
            Joint angles (rad) and rates (rad/s).
        qdd : ndarray (K, 5) or None
            Joint accelerations, rad/s^2; None for the pseudo-static dynamics (RNEA at rest,
            qd = qdd = 0, while the contact points still move with ``qd``).
        fc : ndarray (K, 5, 2)
            Forces [ft, fn] of the ground on O1..O5, N.

        Returns
        -------
        Evaluation
        """
        K = q.shape[0]
        tau, reaction = np.empty((K, NLINK)), np.empty((K, 2))
        points, velocity = np.empty((K, NLINK + 1, 2)), np.empty((K, NLINK, 2))
        rest = np.zeros(NLINK)
        for k in range(K):
            points[k], velocity[k] = self._kinematics(q[k], qd[k])
            fext = self._external(fc[k])
            v, a = (rest, rest) if qdd is None else (qd[k], qdd[k])
            tau[k] = pin.rnea(self.model, self.data, q[k], v, a, fext)
            f1 = self.data.oMi[1].rotation @ self.data.f[1].linear
            reaction[k] = f1[:2]
        return Evaluation(tau=tau, reaction=reaction, points=points, velocity=velocity)

    def positions(self, q: np.ndarray) -> np.ndarray:
        """O0..O5 (K, 6, 2), m, at joint angles q (K, 5), rad."""
        zero = np.zeros(NLINK)
        return np.stack([self._kinematics(qk, zero)[0] for qk in q])
