"""The MJCF of a run's body against getup's own model: masses, inertias, joint positions,
the mass matrix and bias forces, and the plan's torques by MuJoCo's inverse dynamics."""

import json

import mujoco
import numpy as np
import pytest

from getup.io.records import ConfigError
from getup.io.runs import read_run
from getup.model.dynamics import terms_function
from getup.model.kinematics import positions_array
from getup.model.params import load_model
from getup.sim.mujoco.mjcf import (
    build_mjcf,
    compile_mjcf,
    mjcf_from_summary,
    model_from_summary,
    write_mjcf,
)
from getup.sim.mujoco.settings import MujocoSettings

Q_TEST = np.array([[0.3, 1.2, -0.7, -1.9, 0.4], [np.pi / 2, 0.0, 0.0, -np.pi, 0.1],
                   [-0.17, 1.74, -1.83, -1.30, 1.58], [2.1, -0.6, 1.3, 0.8, -2.4]])


@pytest.fixture(scope="module")
def body(small_run):
    summary = json.loads((small_run / "summary.json").read_text())
    model = model_from_summary(summary)[0]
    mj = compile_mjcf(mjcf_from_summary(summary))
    return summary, model, mj


def _body_id(mj, name):
    return mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_BODY, name)


def test_masses_inertias_and_foot(body):
    _summary, model, mj = body
    names = ("shank", "thigh", "trunk", "upper_arm", "forearm")
    for i, name in enumerate(names):
        b = _body_id(mj, name)
        assert mj.body_mass[b] == pytest.approx(model.m[i], rel=1e-12)
        assert mj.body_inertia[b, 1] == pytest.approx(model.I[i], rel=1e-12)  # about y
        # the centre of mass a_i - c_i from the proximal joint (c_i from the distal end)
        assert mj.body_ipos[b] == pytest.approx([model.a[i] - model.c[i], 0, 0], abs=1e-12)
    assert mj.body_mass[_body_id(mj, "foot")] == MujocoSettings().foot_mass
    assert mj.nq == mj.nv == 8 and mj.nu == 5


def _pose(mj, q, foot=(0.0, 0.0, 0.0)):
    d = mujoco.MjData(mj)
    d.qpos[:] = np.r_[foot, q]
    mujoco.mj_kinematics(mj, d)
    return d


def test_joint_positions_match_getup_kinematics(body):
    """Sites O1..O5 and the ankle (x, z) equal getup's P (x, y) at several poses, and a
    pitched foot turns the whole body counter-clockwise."""
    _, model, mj = body
    for q in Q_TEST:
        d = _pose(mj, q)
        P = positions_array(model, q)[0]
        sites = ["ankle"] + [f"O{i}" for i in range(1, 6)]
        got = np.array([d.site(s).xpos[[0, 2]] for s in sites])
        assert np.max(np.abs(got - P)) < 1e-12
        # a foot pitched by phi turns the body by phi about the sole's origin,
        # counter-clockwise in SPEC's x-y plane
        phi = 0.05
        d2 = _pose(mj, q, (0.0, 0.0, phi))
        R = np.array([[np.cos(phi), -np.sin(phi)], [np.sin(phi), np.cos(phi)]])
        want = (R @ P.T).T
        got2 = np.array([d2.site(s).xpos[[0, 2]] for s in sites])
        assert np.max(np.abs(got2 - want)) < 1e-12


def test_mass_matrix_and_bias_match_getup(body):
    """MuJoCo's joint block of M(q) and its bias forces equal getup's B(q) and
    C(q, qd) qd + G(q) (foot at rest)."""
    _, model, mj = body
    dyn = terms_function(model, "reference")
    rng = np.random.default_rng(0)
    for q in Q_TEST:
        qd = rng.normal(size=5)
        d = _pose(mj, q)
        d.qvel[3:] = qd
        mujoco.mj_forward(mj, d)
        M = np.zeros((8, 8))
        mujoco.mj_fullM(mj, d, M)
        B, C, G = (np.asarray(v) for v in dyn(q, qd))
        assert np.max(np.abs(M[3:, 3:] - B)) < 1e-10 * np.max(np.abs(B))
        bias = (C @ qd).ravel() + G.ravel()
        assert np.max(np.abs(d.qfrc_bias[3:] - bias)) < 1e-9 * np.max(np.abs(bias))


def test_inverse_dynamics_gives_the_plans_torques(small_run, body):
    """At every interval's midpoint, MuJoCo's inverse dynamics with the plan's contact
    forces applied at O1..O5 (its own contacts off) gives the plan's torques u_k."""
    summary = body[0]
    mj = compile_mjcf(mjcf_from_summary(summary))
    mj.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    traj = read_run(small_run).traj
    t, q, qd, u, fc = (np.asarray(traj[k]) for k in ("t", "q", "qd", "u", "fc"))
    d = mujoco.MjData(mj)
    worst, scale = 0.0, np.max(np.abs(u))
    for k in range(len(u)):
        h = t[k + 1] - t[k]
        d.qpos[:] = np.r_[0.0, 0.0, 0.0, (q[k] + q[k + 1]) / 2]
        d.qvel[:] = np.r_[0.0, 0.0, 0.0, (qd[k] + qd[k + 1]) / 2]
        d.qacc[:] = np.r_[0.0, 0.0, 0.0, (qd[k + 1] - qd[k]) / h]
        mujoco.mj_inverse(mj, d)
        applied = np.zeros(8)
        mujoco.mj_kinematics(mj, d)
        mujoco.mj_comPos(mj, d)
        for i in range(5):
            point = d.site(f"O{i + 1}").xpos.copy()
            force = np.array([fc[k, i, 0], 0.0, fc[k, i, 1]])
            mujoco.mj_applyFT(mj, d, force, np.zeros(3), point,
                              _body_id(mj, ("shank", "thigh", "trunk", "upper_arm",
                                            "forearm")[i]), applied)
        worst = max(worst, float(np.max(np.abs(d.qfrc_inverse[3:] - applied[3:] - u[k]))))
    # IPOPT's tolerance on the defects (N m s over h), far below the torques' scale
    assert worst < 1e-7 * scale


def test_capsules_and_refusals(body):
    summary, _model, _ = body
    xml = mjcf_from_summary(summary, MujocoSettings(geometry="capsules"))
    mj = compile_mjcf(xml)
    assert mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_GEOM, "link3") >= 0
    with pytest.raises(ConfigError, match="I\\[2\\]"):
        bad = dict(summary, model={**summary["model"], "I": [0.1, 0.1, 0.0, 0.1, 0.1]})
        mjcf_from_summary(bad)
    with pytest.raises(ConfigError, match="q_start"):
        mjcf_from_summary({k: v for k, v in summary.items() if k != "q_start"})
    with pytest.raises(ConfigError, match="geometry"):
        MujocoSettings(geometry="mesh")
    with pytest.raises(ConfigError, match="timestep"):
        MujocoSettings(timestep=0.5)


def test_perturbation_scales_body_and_stiffness(body):
    summary, model, _ = body
    pert = {"m_scale": [1.1, 1, 1, 1, 1], "I_scale": [1, 1, 0.9, 1, 1], "mu": 0.8,
            "kappa_scale": 4.0}
    mj = compile_mjcf(mjcf_from_summary(summary, perturbation=pert))
    assert mj.body_mass[_body_id(mj, "shank")] == pytest.approx(1.1 * model.m[0])
    assert mj.body_inertia[_body_id(mj, "trunk"), 1] == pytest.approx(0.9 * model.I[2])
    sole = mujoco.mj_name2id(mj, mujoco.mjtObj.mjOBJ_GEOM, "sole")
    assert mj.geom_friction[sole, 0] == pytest.approx(0.8)
    assert mj.geom_solref[sole, 0] == pytest.approx(MujocoSettings().solref[0] / 2)


def test_write_mjcf_refuses_to_overwrite(tmp_path):
    model = load_model()
    xml = build_mjcf(model, _contact(), (0.5, 2.4, -2.3, -1.2, 0.4))
    path = write_mjcf(tmp_path / "m.xml", xml)
    with pytest.raises(FileExistsError):
        write_mjcf(path, "other")
    assert path.read_text() == xml
    write_mjcf(path, "other", force=True)
    assert path.read_text() == "other"
    assert [p.name for p in tmp_path.iterdir()] == ["m.xml"]


def _contact():
    from getup.model.params import load_contact

    return load_contact()


def test_hinge_sign_is_counter_clockwise():
    """A positive q_1 raises the shank's tip from +x towards +z (SPEC's x-y)."""
    mj = compile_mjcf(build_mjcf(load_model(), _contact(), (0.0,) * 5))
    d = _pose(mj, np.array([0.1, 0, 0, 0, 0]))
    assert d.site("O1").xpos[2] > load_model().h0
