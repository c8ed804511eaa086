"""Foot events on hand-made traces."""

import numpy as np

from getup.sim import falls

A0F, A0B, MU, DT = 0.2, 0.058, 1.0, 0.005


def _detect(t, foot, mu, a0f, a0b):
    """The first fall of a recorded trace through the loop's FootMonitor, or None."""
    mon = falls.FootMonitor(mu, a0f, a0b, float(t[1] - t[0]))
    for tk, (ft0, fn0, xp) in zip(t, foot):
        fall = mon.update(float(tk), float(ft0), float(fn0), float(xp))
        if fall is not None:
            return fall
    return None


def _trace(n=100, ft=0.0, fn=500.0, xp=0.05):
    t = np.arange(n) * DT
    foot = np.tile([ft, fn, xp], (n, 1)).astype(float)
    return t, foot


def test_steady_foot_does_not_fall():
    t, foot = _trace()
    assert _detect(t, foot, MU, A0F, A0B) is None


def test_short_excursion_is_absorbed_long_one_falls():
    t, foot = _trace()
    foot[10:13, 2] = A0F + 0.02  # 15 ms past the toe: shorter than the dwell
    assert _detect(t, foot, MU, A0F, A0B) is None
    foot[40:44, 2] = A0F + 0.02  # 20 ms: a fall, dated at its start
    fall = _detect(t, foot, MU, A0F, A0B)
    assert fall["kind"] == "tip" and fall["t"] == t[40]


def test_tolerances():
    t, foot = _trace()
    foot[20:60, 2] = A0F + 0.8 * falls.COP_TOL  # within the 5 mm tolerance
    foot[20:60, 0] = 1.04 * MU * 500.0  # within 5 %
    assert _detect(t, foot, MU, A0F, A0B) is None
    foot[20:60, 0] = -1.06 * MU * 500.0
    assert _detect(t, foot, MU, A0F, A0B)["kind"] == "slip"


def test_heel_tip_and_lift_first():
    t, foot = _trace()
    foot[30:50, 2] = -A0B - 0.01
    assert _detect(t, foot, MU, A0F, A0B)["kind"] == "tip"
    foot[25:50, 1] = -1.0  # the foot would be pulled: a lift, whatever x_p says
    foot[25:50, 2] = np.nan
    fall = _detect(t, foot, MU, A0F, A0B)
    assert fall["kind"] == "lift" and fall["t"] == t[25]


def test_alternating_kinds_restart_the_dwell():
    t, foot = _trace()
    foot[10:30:2, 2] = A0F + 0.02  # tip, slip, tip ...: each condition lasts one step
    foot[11:30:2, 0] = 2.0 * 500.0
    assert _detect(t, foot, MU, A0F, A0B) is None


def test_diverged_and_centre_of_pressure():
    assert falls.diverged(np.r_[np.zeros(5), np.full(5, 60.0)], 0.0).startswith("joint rate")
    assert falls.diverged(np.full(10, np.nan), 0.0) == "non-finite state"
    assert "Newton" in falls.diverged(np.zeros(10), 1.0)
    assert falls.diverged(np.zeros(10), 0.0) is None
    xp = falls.centre_of_pressure(np.array([10.0, 5.0]), np.array([-50.0, 0.0]),
                                  np.array([100.0, -1.0]), 0.08)
    assert xp[0] == (10.0 + 0.08 * 50.0) / 100.0 and np.isnan(xp[1])


class _Monitor:
    """A foot monitor that falls (a slip) at the step it is told."""

    def __init__(self, at: float) -> None:
        self.at, self.seen = at, []

    def update(self, t, *foot):
        self.seen.append((t, *foot))
        return {"t": t, "kind": "slip", "detail": "test"} if t >= self.at else None


def test_ending_stops_at_a_divergence_and_at_a_fall_only_when_asked():
    going_on = falls.Ending(_Monitor(at=0.2), stop_on_fall=False)
    assert not going_on(0.1, None, 1.0)
    assert not going_on(0.2, None, 1.0)  # the foot fell: noted, the loop goes on
    assert going_on.fall["kind"] == "slip" and going_on.monitor.seen == [(0.1, 1.0), (0.2, 1.0)]
    assert not going_on(0.3, None, 1.0) and len(going_on.monitor.seen) == 2  # judged once
    assert going_on(0.4, "non-finite state")  # a divergence ends it, the first fall kept
    assert going_on.fall["kind"] == "slip"

    stopping = falls.Ending(_Monitor(at=0.2), stop_on_fall=True)
    assert not stopping(0.1, None, 1.0) and stopping(0.2, None, 1.0)

    diverging = falls.Ending(_Monitor(at=9.0), stop_on_fall=True)
    assert diverging(0.0125, "joint rate 60 rad/s > 50")
    assert diverging.fall == {"t": 0.0125, "kind": "diverged",
                              "detail": "joint rate 60 rad/s > 50 at t = 0.013 s"}
    assert diverging.monitor.seen == []  # a diverged step is not the foot's
