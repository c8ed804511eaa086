"""Falls of a free foot, judged from its motion (SPEC, Simulation, Engines).

On each step, with [x, z, pitch] the sole frame's pose (zero flat at the start position,
pitch counter-clockwise positive) and x_start the sole's x at t = 0:

- ``lift``: the heel (z - a0b sin pitch) or the toe (z + a0f sin pitch) more than
  LIFT_TOL above the ground;
- ``tip``: |pitch| > PITCH_TOL;
- ``slip``: |x - x_start| > SLIP_TOL;

each condition is counted on its own; the first to hold on every step for DWELL seconds is
the fall, dated at the first step of its stretch. ``diverged`` is judged as for getup's plant
(:func:`getup.sim.falls.diverged`, plus MuJoCo's own instability warnings).
"""

from __future__ import annotations

import numpy as np

from getup.sim.falls import DWELL

LIFT_TOL = 0.002
"""Height of the heel or the toe above the ground for a lift, m."""
PITCH_TOL = 0.02
"""|pitch| of the sole for a tip, rad."""
SLIP_TOL = 0.005
"""Distance the sole may slide from where it started, m."""
KINDS = ("lift", "tip", "slip")


def violations(pose: np.ndarray, x_start: float, a0f: float, a0b: float) -> dict[str, str]:
    """The conditions one foot pose violates: {kind: detail}.

    Parameters
    ----------
    pose : ndarray (3,)
        [x m, z m, pitch rad] of the sole frame.
    x_start : float
        The sole's x at t = 0, m.
    a0f, a0b : float
        Sole length ahead of and behind the ankle, m.
    """
    x, z, pitch = (float(v) for v in pose)
    heel, toe = z - a0b * np.sin(pitch), z + a0f * np.sin(pitch)
    out = {}
    if max(heel, toe) > LIFT_TOL:
        out["lift"] = (f"{'heel' if heel >= toe else 'toe'} "
                       f"{1e3 * max(heel, toe):.1f} mm above the ground")
    if abs(pitch) > PITCH_TOL:
        out["tip"] = f"pitch {pitch:+.3f} rad"
    if abs(x - x_start) > SLIP_TOL:
        out["slip"] = f"sole {1e3 * (x - x_start):+.1f} mm from its start"
    return out


class PoseMonitor:
    """Streaming detector of the foot's falls (module docstring).

    Parameters
    ----------
    a0f, a0b : float
        Sole extents, m.
    dt : float
        Step, s.
    x_start : float
        The sole's x at t = 0, m.
    dwell : float
        How long a condition must hold, s.
    """

    def __init__(self, a0f: float, a0b: float, dt: float, x_start: float = 0.0,
                 dwell: float = DWELL) -> None:
        self.a0f, self.a0b, self.dt, self.x_start = a0f, a0b, dt, x_start
        self.need = max(1, round(dwell / dt))
        self.count = dict.fromkeys(KINDS, 0)
        self.start = dict.fromkeys(KINDS, 0.0)
        self.detail = dict.fromkeys(KINDS, "")

    def update(self, t: float, pose: np.ndarray) -> dict | None:
        """Feed the pose at the end of the step starting at t; the fall once it happens."""
        v = violations(pose, self.x_start, self.a0f, self.a0b)
        for kind in KINDS:
            if kind not in v:
                self.count[kind] = 0
                continue
            if self.count[kind] == 0:
                self.start[kind], self.detail[kind] = t, v[kind]
            self.count[kind] += 1
        done = [k for k in KINDS if self.count[k] >= self.need]
        if not done:
            return None
        kind = min(done, key=lambda k: self.start[k])
        return {"t": float(self.start[kind]), "kind": kind,
                "detail": f"{self.detail[kind]} at t = {self.start[kind]:.3f} s, for "
                          f"{self.count[kind] * self.dt * 1e3:.0f} ms"}


def detect(t: np.ndarray, foot_pose: np.ndarray, a0f: float, a0b: float,
           dwell: float = DWELL) -> dict | None:
    """The first fall of a recorded trace, or None.

    Parameters
    ----------
    t : ndarray (M + 1,)
        Times of the poses, s (uniform).
    foot_pose : ndarray (M + 1, 3)
        The sole's pose at t (row 0: the start).
    a0f, a0b, dwell
        As in :class:`PoseMonitor`.
    """
    dt = float(t[1] - t[0]) if len(t) > 1 else 1.0
    mon = PoseMonitor(a0f, a0b, dt, float(foot_pose[0, 0]), dwell)
    for k in range(1, len(t)):
        fall = mon.update(float(t[k - 1]), foot_pose[k])
        if fall is not None:
            return fall
    return None


def rules() -> dict:
    """The foot rules in force, for summary.json."""
    return {"judged_from": "foot motion", "lift_tol": LIFT_TOL, "pitch_tol": PITCH_TOL,
            "slip_tol": SLIP_TOL, "dwell": DWELL}
