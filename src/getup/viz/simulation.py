"""Figures of a simulation and of a Monte Carlo, read only from the sim and run folders.

``simulation_figures(RUN/sim/<label>)`` writes ``figures/tracking.png`` (planned against
simulated joint angles and torques) and ``figures/foot.png`` (the centre of pressure
against the sole, the friction ratio against mu, fn0; a free foot's slip, heel and toe
heights and pitch against the fall rules; the fall marked).
``montecarlo_figures(RUN/sim/mc-<label>)`` writes ``figures/envelope.png`` (the joint-error
envelope of the samples) and ``figures/perturbations.png`` (success against each
perturbation).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from getup.io.names import JOINT_NAMES
from getup.io.runs import read_run
from getup.io.sims import read_montecarlo, read_simulation
from getup.viz.common import placed
from getup.viz.sim_animation import engine_of


def _mark_fall(ax, fall):
    if fall and fall.get("t") is not None:
        ax.axvline(fall["t"], color="red", lw=1.5, ls="--")
        ax.text(fall["t"], ax.get_ylim()[1], f" {fall['kind']}", color="red", va="top")


def simulation_figures(folder: str | Path) -> list[Path]:
    """Write the two figures of one simulation folder; returns their paths.

    ``foot.png`` of a free foot (a MuJoCo simulation's ``foot_pose``) adds its motion: the
    slip, the heel's and the toe's height and the pitch, against the fall rules.
    """
    folder = Path(folder)
    summary, a = read_simulation(folder)
    run = read_run(summary["run"])
    out = folder / "figures"
    out.mkdir(exist_ok=True)
    paths = [out / "tracking.png", out / "foot.png"]
    for path, draw in zip(paths, (_tracking_figure, _foot_figure), strict=True):
        fig = draw(summary, a, run)
        fig.savefig(path, dpi=90)
        plt.close(fig)
    return paths


def _tracking_figure(summary: dict, a: dict, run):
    """Planned against simulated joint angles and torques."""
    t, tk = a["t"], a["t"][:-1]
    fig, axes = plt.subplots(5, 2, figsize=(11, 11), sharex=True)
    for j in range(5):
        ax = axes[j, 0]
        ax.plot(t, a["q_ref"][:, j], "k--", lw=1, label="plan")
        ax.plot(t, a["q"][:, j], lw=1.2, label="simulated")
        ax.set_ylabel(f"q{j + 1} {JOINT_NAMES[j]} (rad)")
        ax = axes[j, 1]
        ax.step(tk, a["u_ff"][:, j], "k--", lw=1, where="post", label="plan")
        ax.plot(tk, a["u"][:, j], lw=1, label="applied")
        ax.set_ylabel(f"u{j + 1} (N m)")
    axes[0, 0].legend(loc="best", fontsize=8)
    axes[0, 1].legend(loc="best", fontsize=8)
    for ax in axes.ravel():
        _mark_fall(ax, summary["fall"])
    axes[-1, 0].set_xlabel("t (s)")
    axes[-1, 1].set_xlabel("t (s)")
    fig.suptitle(f"{summary['controller']['kind']} ({engine_of(summary)}): planned vs "
                 f"simulated ({Path(summary['run']).name}, dt = "
                 f"{summary['plant']['dt'] * 1e3:g} ms)")
    fig.tight_layout()
    return fig


def _foot_figure(summary: dict, a: dict, run):
    """The centre of pressure, the friction ratio and fn0 against the plan's (and a free
    foot's motion)."""
    tr, model = run.traj, summary["plant"]["model"]
    tk = a["t"][:-1]
    ft0, fn0, xp = a["foot"].T
    mu = summary["plant"]["contact"]["mu"]
    tm = 0.5 * (tr["t"][1:] + tr["t"][:-1])
    pfn = tr["foot"][:, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        pxp = (tr["u"][:, 0] - model["h0"] * tr["foot"][:, 0]) / pfn
        ratio = np.abs(ft0) / np.where(fn0 > 0, fn0, np.nan)
        pratio = np.abs(tr["foot"][:, 0]) / pfn
    free = "foot_pose" in a
    fig, axes = plt.subplots(5 if free else 3, 1, figsize=(9, 13 if free else 8), sharex=True)
    ax = axes[0]
    ax.plot(tk, xp, lw=1, label=f"simulated x_p ({'measured' if free else 'exact'})")
    ax.plot(tm, pxp, "k.", ms=4, label="plan x_p (exact)")
    ax.plot(tm, tr["foot"][:, 2], "x", color="gray", ms=4, label="plan u_1/fn0 (paper)")
    for lim in (model["a0f"], -model["a0b"]):
        ax.axhline(lim, color="red", lw=1)
    ax.set_ylim(-model["a0b"] - 0.1, model["a0f"] + 0.1)
    ax.set_ylabel("centre of pressure (m)")
    ax.legend(fontsize=8, loc="best")
    ax = axes[1]
    ax.plot(tk, ratio, lw=1, label="simulated |ft0|/fn0")
    ax.plot(tm, pratio, "k.", ms=4, label="plan")
    ax.axhline(mu, color="red", lw=1, label="mu")
    ax.set_ylim(0, 1.5 * mu)
    ax.set_ylabel("friction ratio")
    ax.legend(fontsize=8, loc="best")
    ax = axes[2]
    ax.plot(tk, fn0, lw=1, label="simulated fn0")
    ax.plot(tm, pfn, "k.", ms=4, label="plan fn0")
    ax.axhline(0, color="red", lw=1)
    ax.set_ylabel("fn0 (N)")
    ax.legend(fontsize=8, loc="best")
    if free:
        _foot_motion(axes[3:], a, model, summary["plant"].get("fall_rules") or {})
    axes[-1].set_xlabel("t (s)")
    for ax in axes:
        _mark_fall(ax, summary["fall"])
    fig.tight_layout()
    return fig


def _foot_motion(axes, a: dict, model: dict, rules: dict) -> None:
    """A free foot's slip and heel and toe heights (mm), and its pitch (rad)."""
    t, pose = a["t"], a["foot_pose"]
    ends = placed(pose, np.array([[-model["a0b"], 0.0], [model["a0f"], 0.0]]))
    ax = axes[0]
    ax.plot(t, 1e3 * (pose[:, 0] - pose[0, 0]), lw=1, label="slip x - x(0)")
    ax.plot(t, 1e3 * ends[:, 0, 1], lw=1, label="heel height")
    ax.plot(t, 1e3 * ends[:, 1, 1], lw=1, label="toe height")
    for key, style, name in (("slip_tol", ":", "slip"), ("lift_tol", "-", "lift")):
        if rules.get(key) is not None:
            ax.axhline(1e3 * rules[key], color="red", lw=1, ls=style, label=f"{name} rule")
    if rules.get("slip_tol") is not None:
        ax.axhline(-1e3 * rules["slip_tol"], color="red", lw=1, ls=":")
    ax.set_ylabel("foot (mm)")
    ax.legend(fontsize=8, loc="best")
    ax = axes[1]
    ax.plot(t, pose[:, 2], lw=1, label="pitch")
    if rules.get("pitch_tol") is not None:
        for sign in (1, -1):
            ax.axhline(sign * rules["pitch_tol"], color="red", lw=1)
    ax.set_ylabel("foot pitch (rad)")
    ax.legend(fontsize=8, loc="best")


def montecarlo_figures(folder: str | Path) -> list[Path]:
    """Write the envelope and success-by-perturbation figures of a Monte Carlo folder."""
    folder = Path(folder)
    res = read_montecarlo(folder)
    if res.get("format") != "getup.mc/1":
        raise ValueError(f"{folder}: unknown Monte Carlo format {res.get('format')!r}")
    out = folder / "figures"
    out.mkdir(exist_ok=True)
    samples = [s for s in res["samples"] if s.get("error_trace")]
    fig, ax = plt.subplots(figsize=(9, 4.5))
    L = max((len(s["error_trace"]["max_error"]) for s in samples), default=0)
    if samples:
        dt = samples[0]["error_trace"]["dt"]
        E = np.full((len(samples), L), np.nan)
        for i, s in enumerate(samples):
            e = np.asarray(s["error_trace"]["max_error"], dtype=float)
            E[i, :len(e)] = e
            ax.plot(np.arange(len(e)) * dt, e, color="C0" if s["success"] else "C3",
                    lw=0.5, alpha=0.4)
        tt = np.arange(L) * dt
        ok = E[[s["success"] for s in samples]]
        if len(ok):
            ax.fill_between(tt, np.nanpercentile(ok, 5, axis=0), np.nanpercentile(ok, 95, axis=0),
                            color="C0", alpha=0.3, label="5-95 % of the survivors")
    ax.axhline(0.3, color="red", lw=1, label="0.3 rad")
    ax.set_yscale("log")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("max_j |q - q_ref| (rad)")
    ax.set_title(f"{res['controller']['kind']}, {res['done']} samples, kick {res['kick']} rad/s: "
                 f"{100 * (res['success_rate'] or 0):.0f} % survive (red: failed)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    paths = [out / "envelope.png"]
    fig.savefig(paths[0], dpi=90)
    plt.close(fig)

    rows = res["samples"]
    feats = {"mu": [r["perturbation"]["mu"] for r in rows],
             "kappa scale": [r["perturbation"]["kappa_scale"] for r in rows],
             "total mass scale": [float(np.mean(r["perturbation"]["m_scale"])) for r in rows],
             "kick time (s)": [r["perturbation"]["kick"]["t"] for r in rows]}
    ok = np.array([r["success"] for r in rows])
    fig, axes = plt.subplots(1, 4, figsize=(13, 3.5), sharey=True)
    for ax, (name, v) in zip(axes, feats.items()):
        v = np.asarray(v)
        jitter = np.random.default_rng(0).uniform(-0.08, 0.08, len(v))
        ax.scatter(v[ok], 1 + jitter[ok], s=10, color="C0", label="survived")
        ax.scatter(v[~ok], jitter[~ok], s=10, color="C3", label="failed")
        ax.set_xlabel(name)
        if name == "kappa scale":
            ax.set_xscale("log")
    axes[0].set_yticks([0, 1], ["failed", "survived"])
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    paths.append(out / "perturbations.png")
    fig.savefig(paths[1], dpi=90)
    plt.close(fig)
    return paths
