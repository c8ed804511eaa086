"""A small synthetic run folder for the visualisation tests (no solver involved).

The motion rises from a crouch to standing with a smooth ramp of the joint angles; the
positions come from planar forward kinematics, the forces are made up but finite and
consistent with the conventions of docs/conventions.md (fn >= 0, |ft| <= mu fn, CoP on the sole).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from getup.io.runs import write_run
from getup.model.params import load_model

_MODEL = load_model()  # the shipped Table I body
A = np.array(_MODEL.a)
C, M, INERTIA = list(_MODEL.c), list(_MODEL.m), list(_MODEL.I)
H0, A0F, A0B, G = _MODEL.h0, _MODEL.a0f, _MODEL.a0b, _MODEL.g
Q_START = np.array([0.5, 2.4, -2.3, -1.2, 0.4])
Q_GOAL = np.array([np.pi / 2, 0.0, 0.0, -np.pi, 0.0])


def kinematics(q: np.ndarray) -> np.ndarray:
    """O0..O5, shape (n, 6, 2) in m, of joint angles q (n, 5) in rad."""
    theta = np.cumsum(q, axis=1)
    P = np.zeros((q.shape[0], 6, 2))
    P[:, 0] = (0.0, H0)
    for i in range(5):
        P[:, i + 1] = P[:, i] + A[i] * np.stack((np.cos(theta[:, i]), np.sin(theta[:, i])), 1)
    return P


def motion(N: int, T: float, lag: float = 0.0) -> dict[str, np.ndarray]:
    """Node arrays t, q, qd, u, P of a smooth crouch-to-stand motion; ``lag`` delays it."""
    t = np.linspace(0.0, T, N + 1)
    s = np.clip(t / T - lag, 0.0, 1.0)
    ramp = 0.5 - 0.5 * np.cos(np.pi * s)
    q = Q_START + ramp[:, None] * (Q_GOAL - Q_START)
    qd = np.gradient(q, t, axis=0)
    tm = 0.5 * (t[:-1] + t[1:])
    u = 40.0 * np.sin(2 * np.pi * tm[:, None] / T + np.arange(5)) * np.array([1, 2, 2, 0.5, 0.3])
    return {"t": t, "q": q, "qd": qd, "u": u, "P": kinematics(q)}


def make_run(path: Path, N: int = 12, T: float = 2.0, *, warm: bool = True,
             contacts: tuple[int, ...] = (1, 4, 5), bounds: dict | None = None,
             task: str = "T1", stages: str = "2S") -> Path:
    """Write a synthetic run folder at ``path`` and return it."""
    traj = motion(N, T)
    t = traj["t"]
    tm = 0.5 * (t[:-1] + t[1:])
    weight = sum(M) * G
    fc = np.zeros((N, 5, 2))
    for i in contacts:
        fn = 0.25 * weight * np.clip(1.0 - tm / (0.6 * T) - 0.05 * i, 0.0, None)
        fc[:, i - 1, 1] = fn
        fc[:, i - 1, 0] = -0.5 * fn * np.tanh(np.sin(3 * tm + i))
    fn0 = weight - fc[:, :, 1].sum(axis=1)
    cop = 0.05 + 0.1 * np.sin(2 * np.pi * tm / T)
    foot = np.stack((0.1 * fn0 * np.cos(tm), fn0, cop), axis=1)
    traj["u"][:, 0] = cop * fn0
    traj.update(fc=fc, foot=foot)
    warm_traj = None
    if warm:
        warm_traj = motion(N, T, lag=0.1)
    stage_list = [{"status": "Solve_Succeeded", "success": True, "iterations": 31,
                   "wall_s": 1.5, "objective": 12.5, "N": N}]
    if stages == "2S":
        stage_list.insert(0, {"status": "Solve_Succeeded", "success": True, "iterations": 270,
                              "wall_s": 0.5, "objective": 10.25, "N": 30})
    summary = {
        "task": task, "q_start": Q_START.tolist(), "q_goal": Q_GOAL.tolist(), "T": T, "N": N,
        "strategy": {"forces": "A", "contacts": "F+C" if len(contacts) < 5 else "F",
                     "stages": stages},
        "active_contacts": list(contacts),
        "contact": {"kappa": 1e5, "f0": 200.0, "xdot_hat": 0.02, "mu": 1.0},
        "model": {"a": A.tolist(), "c": C, "m": M, "I": INERTIA, "h0": H0, "a0f": A0F,
                  "a0b": A0B, "g": G},
        "weights": {"u": [1, 1, 1, 1, 1], "qd": 0.1, "dqd": 1.0, "du": 0.1},
        "stages": stage_list, "success": True,
        "iterations": sum(s["iterations"] for s in stage_list),
        "wall_s": sum(s["wall_s"] for s in stage_list),
        "provenance": {"getup": "0.1.0", "casadi": "3.8.2", "ipopt": "3.14.x",
                       "linear_solver": "mumps", "python": "3.11", "platform": "linux",
                       "date": "2025-01-01T00:00:00"},
    }
    if bounds is not None:
        summary["bounds"] = bounds
    return write_run(path, summary, traj, warm_traj)


def foot_motion(t: np.ndarray) -> np.ndarray:
    """A free foot's synthetic [x, z, pitch] (M+1, 3): sliding, rising, rocking."""
    return np.stack((0.02 * t, 0.004 * np.sin(3 * t), 0.15 * np.sin(2 * t)), axis=1)


def make_simulation(run_dir: Path, label: str = "qp", dt: float = 0.01,
                    fall: dict | None = None, force: bool = False, controller: str | None = None,
                    engine: str = "getup") -> Path:
    """Write a synthetic simulation folder ``run_dir/sim/<label>`` of the run's plan.

    ``engine`` "mujoco": a MuJoCo folder (``plant.engine``, the foot free at
    :func:`foot_motion`, the MuJoCo arrays and the run's model.xml)."""
    from getup.io.runs import read_run
    from getup.io.sims import write_simulation

    run = read_run(run_dir)
    T = float(run.summary["T"])
    t = np.arange(0.0, T + 1.0 + dt / 2, dt)
    M = len(t) - 1
    q_ref = np.stack([np.interp(t, run.traj["t"], run.traj["q"][:, j]) for j in range(5)], 1)
    q = q_ref + 0.01 * np.sin(t)[:, None]
    fc = np.zeros((M, 5, 2))
    fc[:, 4, 1] = 50.0
    weight = sum(M_ for M_ in run.summary["model"]["m"]) * run.summary["model"]["g"]
    foot = np.tile([5.0, weight - 50.0, 0.05], (M, 1))
    arrays = {"t": t, "q": q, "qd": np.gradient(q, t, axis=0), "u": np.zeros((M, 5)),
              "u_ff": np.zeros((M, 5)), "q_ref": q_ref, "fc": fc, "foot": foot}
    summary = {"run": str(run_dir.resolve()), "controller": {"kind": controller or label},
               "plant": {"engine": engine, "integrator": "radau2", "dt": dt,
                         "contact": run.summary["contact"], "model": run.summary["model"]},
               "perturbation": None, "duration": float(t[-1]), "success": fall is None,
               "fall": fall, "max_error": 0.01, "final_error": 0.001, "final_rate": 0.01,
               "divergence_t": None, "saturated": 0.0, "touches_outside_F": [5],
               "wall_s": 0.1, "provenance": {}}
    files = None
    if engine == "mujoco":
        pose = foot_motion(t)
        arrays.update(foot_pose=pose, mj_qpos=np.hstack((pose, q)),
                      mj_qvel=np.hstack((np.gradient(pose, t, axis=0), arrays["qd"])))
        from getup.sim.mujoco.mjcf import mjcf_from_summary

        files = {"model.xml": mjcf_from_summary(run.summary)}
    return write_simulation(run_dir / "sim" / label, summary, arrays, files, force=force)
