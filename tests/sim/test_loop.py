"""Closed loop on a small plan: the QP's rows hold at every step, the sim folder follows
docs/conventions.md, a small Monte Carlo runs end to end; margins leave the paper's problem
unchanged."""

import json

import numpy as np
import pytest

from getup.io.sims import SUMMARY_KEYS, read_simulation
from getup.sim import montecarlo
from getup.sim.foot_qp import FootQp
from getup.sim.simulate import load_setting, run_loop, simulate


def test_qp_rows_hold_at_every_step(setting, monkeypatch):
    """Every QP solution satisfies its rows (with their slacks, used on < 2 % of the steps
    of a nominal run of the paper's plan) and the torque limits."""
    seen = []
    original = FootQp.__call__

    def spy(self, k, x, measured):
        u = original(self, k, x, measured)
        z = self._call.res[0]
        A = self._call.args[self._index["a"]].reshape(self.nrow, self.nv, order="F")
        lb = self._call.args[self._index["lba"]]
        seen.append((np.min((A @ z - lb)[:5]), np.max(z[5:8]), np.max(np.abs(u) - self.u_max)))
        return u

    monkeypatch.setattr(FootQp, "__call__", spy)
    _result, arrays = run_loop(setting, "qp")
    rows = np.array(seen)
    assert len(rows) == len(arrays["u"])
    assert rows[:, 0].min() > -1e-6      # A z >= lb
    assert np.mean(rows[:, 1] > 1e-6) < 0.02  # slack on under 2 % of the steps
    assert rows[:, 2].max() <= 1e-9      # torque limits


def test_simulation_folder_follows_spec(small_run, setting):
    summary = simulate(small_run, "tvlqr", setting=setting, label="spec")
    folder = small_run / "sim" / "spec"
    on_disk, arrays = read_simulation(folder)
    assert set(SUMMARY_KEYS) <= set(on_disk)
    assert on_disk["format"] == "getup.sim/1" and on_disk["controller"]["kind"] == "tvlqr"
    M = len(arrays["u"])
    assert arrays["t"].shape == (M + 1,) and arrays["fc"].shape == (M, 5, 2)
    assert np.allclose(np.diff(arrays["t"]), summary["plant"]["dt"])
    assert on_disk["duration"] == pytest.approx(setting.ref.T + 2.0)
    assert set(on_disk["plant"]["contact"]) == {"kappa", "f0", "xdot_hat", "mu"}


def test_open_loop_diverges(setting):
    result, _ = run_loop(setting, "open", record=False)
    assert result["divergence_t"] is not None and result["divergence_t"] < setting.ref.T


def test_small_monte_carlo(small_run):
    res = montecarlo.run_montecarlo(small_run, "tvlqr", n=3, seed=1, kick=0.2, label="t",
                                    jobs=2)
    on_disk = json.loads((small_run / "sim" / "mc-t" / "results.json").read_text())
    assert on_disk["format"] == "getup.mc/1" and len(on_disk["samples"]) == 3
    for key in ("run", "controller", "n", "seed", "kick", "success_rate", "ci95",
                "success_rate_recoverable", "samples", "wall_s", "provenance"):
        assert key in on_disk
    for s in on_disk["samples"]:
        assert {"index", "perturbation", "recoverable", "success", "fall", "max_error",
                "final_error"} <= set(s)
    assert [s["perturbation"] for s in res["samples"]] == montecarlo.draw_samples(
        3, 1, 0.2, setting_T(small_run))
    # A sample is reproduced from its record alone: its perturbation and kick.
    s0 = on_disk["samples"][0]
    plant = {k: v for k, v in s0["perturbation"].items() if k != "kick"}
    again, _ = run_loop(load_setting(small_run), "tvlqr", perturbation=plant,
                        kick=s0["perturbation"]["kick"], record=False)
    assert again["max_error"] == pytest.approx(s0["max_error"], rel=1e-9)
    assert again["fall"] == s0["fall"] and again["success"] is s0["success"]


def test_monte_carlo_takes_the_sharp_law(small_run, setting):
    res = montecarlo.run_montecarlo(small_run, "tvlqr", n=1, seed=2, label="sharp", jobs=1,
                                    contact="sharp")
    assert res["plant"]["contact_kind"] == "sharp"
    assert res["plant"]["contact"]["kappa"] == pytest.approx(4 * setting.contact.kappa)
    with pytest.raises(ValueError, match="contact"):
        montecarlo.run_montecarlo(small_run, "tvlqr", n=1, contact="soft")
    with pytest.raises(ValueError, match="seed"):
        montecarlo.run_montecarlo(small_run, "tvlqr", n=1, seed=-1)


def setting_T(run):
    return float(json.loads((run / "summary.json").read_text())["T"])


def test_wilson_interval():
    lo, hi = montecarlo.wilson(95, 100)
    assert lo == pytest.approx(0.888, abs=2e-3) and hi == pytest.approx(0.978, abs=2e-3)
    assert montecarlo.wilson(0, 10)[0] == 0.0


def test_bad_inputs(small_run, setting):
    with pytest.raises(ValueError, match="samples"):
        montecarlo.run_montecarlo(small_run, n=0)
    with pytest.raises(ValueError, match="controller"):
        run_loop(setting, "pid")
    with pytest.raises(ValueError, match="dt"):
        load_setting(small_run, dt=-0.001)



def test_qp_estimates_contact_stiffness(solve_small):
    """On a plant with kappa x 2.5 the qp controller's estimate (from the foot reaction
    alone) comes near 2.5 while T1's knee and hand carry load; off, it stays 1."""
    from getup.sim import foot_qp
    from getup.sim.compliance import ComplianceSettings

    code, run = solve_small("T1", N=30)
    assert code == 0
    seen = []
    original = foot_qp.FootQp.__call__

    def spy(self, k, x, measured):
        seen.append(self.filter.theta)
        return original(self, k, x, measured)

    foot_qp.FootQp.__call__ = spy
    try:
        st = load_setting(run)
        pert = {"kappa_scale": 2.5}
        run_loop(st, "qp", perturbation=pert, record=False)
        on = np.exp(seen[-1])  # the paper's plan: the loop ends at a fall near 0.47 s
        seen.clear()
        run_loop(st, "qp", perturbation=pert, record=False,
                 compliance=ComplianceSettings(enabled=False))
    finally:
        foot_qp.FootQp.__call__ = original
    assert 1.6 < on < 3.2
    assert not any(seen)


def test_the_qp_solver_prints_nothing(setting, capfd):
    """qpOASES prints its licence for every new solver memory: 200 times in a 100-sample
    Monte Carlo before the controller silenced it."""
    run_loop(setting, "qp")
    out, _err = capfd.readouterr()
    assert "qpOASES" not in out


@pytest.mark.parametrize(("perturbation", "kick", "text"), [
    ({"mass_scale": [2.0] * 5}, None, "perturbation.mass_scale: unknown"),
    ({"m_scale": [1.1, 1.1]}, None, "perturbation.m_scale: .* five positive factors"),
    ({"mu": -1.0}, None, "perturbation.mu: -1.0 is not a positive number"),
    (None, {"t": 1.0, "dqd": [1.0]}, "five finite rates"),
    (None, {"t": 1.0}, "kick: .* is not"),
])
def test_a_bad_perturbation_or_kick_is_refused_before_any_step(setting, perturbation, kick,
                                                               text):
    with pytest.raises(ValueError, match=text):
        run_loop(setting, "open", perturbation=perturbation, kick=kick, record=False)


def test_a_label_stays_inside_the_sim_folder(small_run, setting):
    for bad in ("../../escape", "a/b", ".."):
        with pytest.raises(ValueError, match="is not a folder name"):
            simulate(small_run, "open", setting=setting, label=bad)
        with pytest.raises(ValueError, match="is not a folder name"):
            montecarlo.run_montecarlo(small_run, "open", n=1, label=bad)
    assert not (small_run.parent / "escape").exists()


def test_monte_carlo_samples_are_drawn_as_they_run(small_run, monkeypatch):
    """A large n draws no sample before the first runs (memory does not grow with n)."""
    drawn, ran = [], []
    real_rng = np.random.default_rng

    class Counting:
        def __init__(self, seed):
            self.rng = real_rng(seed)

        def uniform(self, *args):
            return self.rng.uniform(*args)

        def normal(self, size):
            drawn.append(len(ran))  # one normal draw a sample: how many had run by then
            return self.rng.normal(size=size)

    def one(task):
        ran.append(task[0])
        if len(ran) == 3:
            raise KeyboardInterrupt
        return {"index": task[0], "perturbation": task[1], "success": True, "fall": None,
                "max_error": 0.0, "final_error": 0.0}

    monkeypatch.setattr(montecarlo.np.random, "default_rng", Counting)
    monkeypatch.setattr(montecarlo, "_one", one)
    res = montecarlo.run_montecarlo(small_run, "open", n=10_000, seed=0, label="lazy", jobs=1)
    assert res["interrupted"] and res["done"] == 2 and drawn == [0, 1, 2]
    monkeypatch.undo()
    assert [s["perturbation"] for s in res["samples"]] == montecarlo.draw_samples(
        2, 0, 0.2, setting_T(small_run))
