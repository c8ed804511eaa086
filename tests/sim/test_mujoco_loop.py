"""The MuJoCo engine: the foot's fall rules on hand-made traces, a simulation folder that
MuJoCo alone replays, and a small MuJoCo Monte Carlo end to end."""

import numpy as np
import pytest

from getup.io.sims import MUJOCO_ARRAYS, SUMMARY_KEYS, read_montecarlo, read_simulation
from getup.sim.montecarlo import run_montecarlo
from getup.sim.mujoco import footfalls
from getup.sim.mujoco.engine import replay
from getup.sim.mujoco.loop import simulate
from getup.sim.mujoco.settings import MujocoSettings

A0F, A0B, DT = 0.2, 0.058, 0.0025


def _trace(n=40, x=0.0, z=0.0, pitch=0.0):
    pose = np.zeros((n + 1, 3))
    pose[:, 0], pose[:, 1], pose[:, 2] = x, z, pitch
    pose[0] = 0.0
    return np.arange(n + 1) * DT, pose


def _fall(pose_t):
    t, pose = pose_t
    return footfalls.detect(t, pose, A0F, A0B)


def test_a_foot_at_rest_does_not_fall():
    assert _fall(_trace(z=-0.0005, pitch=0.001)) is None  # sunk 0.5 mm, toe 0.2 mm up


def test_lift_needs_two_millimetres_for_twenty_milliseconds():
    t, pose = _trace(n=40)
    pose[5:12, 1] = 0.003      # 7 steps = 17.5 ms: absorbed
    assert _fall((t, pose)) is None
    pose[5:14, 1] = 0.003      # 9 steps: a lift dated at its first step
    fall = _fall((t, pose))
    assert fall["kind"] == "lift" and fall["t"] == pytest.approx(4 * DT)
    t, pose = _trace(z=0.0019)
    assert _fall((t, pose)) is None


def test_heel_and_toe_heights_follow_the_pitch():
    # pitched toe-up about the heel: the toe rises a0f sin(pitch) = 2.4 mm
    t, pose = _trace(z=A0B * np.sin(0.012), pitch=0.012)
    fall = _fall((t, pose))
    assert fall["kind"] == "lift" and "toe" in fall["detail"]
    t, pose = _trace(z=A0B * np.sin(0.008), pitch=0.008)   # toe 1.6 + 0.5 mm: 2.1 mm
    assert _fall((t, pose))["kind"] == "lift"
    t, pose = _trace(z=-A0F * np.sin(-0.03), pitch=-0.03)   # heel up 7.7 mm (toe down)
    assert "heel" in _fall((t, pose))["detail"]


def test_tip_and_slip():
    t, pose = _trace(z=-A0F * np.sin(0.025), pitch=0.025)   # pressed toe down, pitched
    assert _fall((t, pose))["kind"] == "tip"
    t, pose = _trace(z=-A0F * np.sin(0.019), pitch=0.019)
    assert _fall((t, pose)) is None
    t, pose = _trace(x=0.0049)
    assert _fall((t, pose)) is None
    t, pose = _trace(x=-0.0051)
    assert _fall((t, pose))["kind"] == "slip"


def test_the_first_condition_to_last_wins():
    t, pose = _trace(n=60)
    pose[3:, 0] = 0.006        # slipping from step 3
    pose[6:, 1] = 0.003        # lifting from step 6
    fall = _fall((t, pose))
    assert fall["kind"] == "slip" and fall["t"] == pytest.approx(2 * DT)
    pose[3:5, 0] = 0.0         # the slip restarts at step 5: still before the lift
    pose[10, 0] = 0.0          # and again at step 11: the lift is now first
    assert _fall((t, pose))["kind"] == "lift"


@pytest.mark.parametrize("kick", [None, {"t": 0.3, "dqd": [0.1, -0.1, 0.05, 0.0, 0.2]}])
def test_a_simulation_folder_replays_in_mujoco_alone(small_run, setting, kick):
    label = "mj" if kick is None else "mj-kick"
    summary = simulate(small_run, "qp", label=label, kick=kick, setting=setting)
    folder = small_run / "sim" / label
    on_disk, arrays = read_simulation(folder)
    assert set(SUMMARY_KEYS) <= set(on_disk) and set(MUJOCO_ARRAYS) <= set(arrays)
    plant = on_disk["plant"]
    assert plant["engine"] == "mujoco" and plant["version"] == "4.0.0"
    for key in ("timestep", "substeps", "integrator", "cone", "impratio", "solref", "solimp",
                "foot_mass", "geometry"):
        assert key in plant
    assert plant["substeps"] * plant["timestep"] == pytest.approx(plant["dt"])
    assert on_disk["controller"]["sensors"]["joint_state"] == "ground"
    M = len(arrays["u"])
    assert arrays["mj_qpos"].shape == (M + 1, 8) and arrays["foot_pose"].shape == (M + 1, 3)
    assert np.array_equal(arrays["q"], arrays["mj_qpos"][:, 3:])
    qpos, qvel = replay((folder / "model.xml").read_text(), arrays["mj_qpos"][0],
                        arrays["mj_qvel"][0], arrays["u"], plant["dt"], plant["substeps"],
                        (on_disk["perturbation"] or {}).get("kick"))
    assert np.array_equal(qpos, arrays["mj_qpos"]) and np.array_equal(qvel, arrays["mj_qvel"])
    assert summary["fall"] == on_disk["fall"]
    # the start is a settled rest: the body at rest at t = 0, the foot on the floor
    assert np.max(np.abs(arrays["mj_qvel"][0])) < 1e-2
    assert abs(arrays["foot_pose"][0, 1]) < 1e-3


def test_the_foot_reaction_is_the_soles(small_run, setting):
    """On a standing start the sole carries the body and the foot (M g + 1 kg g) with its
    centre of pressure on the sole."""
    simulate(small_run, "open", label="mj-open", setting=setting)
    _, arrays = read_simulation(small_run / "sim" / "mj-open")
    fn0 = arrays["foot"][0, 1]
    weight = setting.model.weight + MujocoSettings().foot_mass * setting.model.g
    assert fn0 == pytest.approx(weight, rel=0.05)
    assert -setting.model.a0b <= arrays["foot"][0, 2] <= setting.model.a0f


def test_small_mujoco_monte_carlo_end_to_end(small_run):
    results = run_montecarlo(small_run, "qp", n=2, seed=3, kick=0.2, label="mj-mc",
                             jobs=1, engine="mujoco")
    on_disk = read_montecarlo(small_run / "sim" / "mc-mj-mc")
    assert on_disk["plant"]["engine"] == "mujoco" and on_disk["done"] == 2
    assert "sqrt(kappa_scale)" in on_disk["plant"]["kappa_scale_applies_to"]
    for row in results["samples"]:
        assert row["max_error"] is not None, row["fall"]  # the loop ran, raised nothing
        assert row["fall"] is None or row["fall"]["kind"] in ("lift", "tip", "slip",
                                                              "diverged")
    with pytest.raises(ValueError, match="engine"):
        run_montecarlo(small_run, "qp", n=1, engine="bullet")


def test_observer_noise_is_seeded_and_the_delay_one_period():
    from getup.sim.mujoco.sensors import Observer, Sensors

    x = [np.full(10, float(k)) for k in range(4)]
    f = [np.array([k, 10.0 * k]) for k in range(4)]
    late = Observer(Sensors(delay=1))
    seen = [late(xk, fk) for xk, fk in zip(x, f)]
    assert np.array_equal(seen[0][0], x[0])            # nothing before t = 0
    assert all(np.array_equal(seen[k][0], x[k - 1]) and np.array_equal(seen[k][1], f[k - 1])
               for k in range(1, 4))
    noisy = Sensors(encoder_noise=1e-3, rate_noise=0.1, force_noise=2.0)
    a, b = Observer(noisy, seed=(0, 1)), Observer(noisy, seed=(0, 1))
    xa, fa = a(x[1], f[1])
    xb, fb = b(x[1], f[1])
    assert np.array_equal(xa, xb) and np.array_equal(fa, fb) and not np.array_equal(xa, x[1])
    assert np.max(np.abs(xa[:5] - x[1][:5])) < 6e-3 and np.array_equal(x[1], np.ones(10))
    xc, _ = Observer(noisy, seed=(0, 2))(x[1], f[1])
    assert not np.array_equal(xa, xc)
    with pytest.raises(ValueError, match="delay"):
        Sensors(delay=2)
    with pytest.raises(ValueError, match="rate_noise"):
        Sensors(rate_noise=-1.0)


@pytest.mark.parametrize("delay", [0, 1])
def test_predictor_is_exact_on_its_own_model(setting, delay):
    """Fed late measurements of its own model's motion, the estimate is the present state
    (the prediction over the delay uses the torques applied since)."""
    from getup.sim.mujoco.estimator import Predictor
    from getup.sim.plant import Plant

    model = Plant(setting.model, setting.contact, setting.dt, setting.method,
                  setting.functions)
    truth = Plant(setting.model, setting.contact, setting.dt, setting.method,
                  setting.functions)
    est = Predictor(model, delay, rate_gain=0.3)
    x, z = np.r_[setting.ref.q[0], setting.ref.qd[0]], truth.guess()
    xs, worst = [x], 0.0
    for k in range(40):
        y = xs[max(0, k - delay)]
        x_hat = est(y)
        if k > delay + 1:
            worst = max(worst, float(np.max(np.abs(x_hat - xs[k]))))
        u = setting.ref.u[0] + 5.0 * np.sin(0.3 * k)
        est.applied_torque(u)
        st = truth.step(xs[k], u, z)
        z = st.z
        xs.append(st.x1)
    assert worst < 1e-9


def test_the_settle_ends_at_rest_under_the_plans_first_torques(setting):
    """Locked, the joints hold the start pose; then free under the plan's first torques the
    body comes to rest on MuJoCo's floor within 0.01 rad of it (the issue's rest criterion);
    and the record says how long each phase was and how far the joints moved."""
    from getup.sim.mujoco.engine import plant_for

    u0 = setting.ref.u[0]
    locked, _ = plant_for(setting, None, MujocoSettings(settle_free=0.0))
    free, (_, _, s) = plant_for(setting, None, MujocoSettings())
    q0 = setting.ref.q[0]
    a = locked.settle(q0, 0.3, u0, 0.0)
    b = free.settle(q0, s.settle, u0, s.settle_free)
    assert a["free"] == 0.0 and a["shift"] < 1e-3
    assert b["free"] == s.settle_free > 0 and b["shift"] < 0.01 and b["rate"] < 0.05
    assert not np.array_equal(locked.data.qpos, free.data.qpos)  # the free phase moved it
    with pytest.raises(Exception, match="settle_free"):
        MujocoSettings(settle_free=-0.1)
