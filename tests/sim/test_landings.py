"""Touchdowns and landing force ratios on hand-made traces."""

import numpy as np
import pytest

from getup.sim.landings import landing_ratios, touchdowns


def test_a_touchdown_follows_a_quiet_spell_and_a_point_loaded_from_the_start_is_none():
    dt = 0.01
    fn = np.zeros(60)
    fn[:5] = 100.0      # loaded at t = 0 (a lying start): no touchdown
    fn[20:30] = 50.0    # lands at index 20 after 15 quiet samples (0.15 s > 0.1 s)
    fn[33:40] = 50.0    # back after 0.03 s: the same landing bouncing, not a new one
    fn[52:] = 50.0      # 0.12 s quiet: a new touchdown
    assert touchdowns(fn, dt) == [20, 52]


def test_the_ratios_compare_the_window_with_the_plan_interpolated_at_the_same_times():
    plan_t = np.linspace(0.0, 1.0, 11)          # intervals of 0.1 s, midpoints 0.05 ... 0.95
    plan_fn = np.zeros((10, 5))
    plan_fn[5:, 4] = 200.0                      # the hand carries 200 N from interval 5
    plan_fn[4, 4] = 100.0                       # midpoint 0.45 s: 100 N
    t = np.arange(400) * 0.0025
    fn = np.zeros((400, 5))
    k0 = 180                                    # touchdown at 0.45 s
    fn[k0:, 4] = 150.0
    fn[k0, 4] = 1500.0                          # the impact, one period
    fn[k0:, 1] = 999.0                          # point 2 is outside F: ignored
    (land,) = landing_ratios(plan_t, plan_fn, t, fn, (1, 5))
    w = t[k0:k0 + 8]                            # 20 ms = 8 periods
    plan = 100.0 + (w - 0.45) / 0.1 * 100.0     # linear between the midpoints 0.45 and 0.55
    sim = np.full(8, 150.0)
    sim[0] = 1500.0
    assert land["point"] == 5 and land["t"] == pytest.approx(0.45)
    assert land["mean_ratio"] == pytest.approx(sim.mean() / plan.mean())
    assert land["peak_ratio"] == pytest.approx(1500.0 / plan.max())
    assert land["peak_plan"] == pytest.approx(plan.max())
