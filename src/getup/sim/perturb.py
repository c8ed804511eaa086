"""What a simulation's plant may differ in from the run: a sharper law, a perturbation, a kick.

Refused with ``ValueError`` naming the key: an unknown perturbation key, a scale list not of
five positive factors, a kick that is not {'t': s >= 0, 'dqd': five rad/s}.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from getup.model.params import ContactParams, ModelParams
from getup.sim.plant import sharp

PERTURBATION_KEYS = ("m_scale", "I_scale", "mu", "kappa_scale")
"""What a perturbation may change (:func:`perturbed`)."""


def check_perturbation(p: dict) -> None:
    """Refuse an unknown key, a scale list not of five positive factors, a bad number."""
    for key, value in p.items():
        if key not in PERTURBATION_KEYS:
            raise ValueError(f"perturbation.{key}: unknown (known: "
                             f"{', '.join(PERTURBATION_KEYS)})")
        try:
            values = np.asarray(value, dtype=float).ravel()
        except (TypeError, ValueError):
            values = np.zeros(0)
        want = 5 if key in ("m_scale", "I_scale") else 1
        if values.size != want or not np.all(np.isfinite(values)) or not np.all(values > 0):
            raise ValueError(f"perturbation.{key}: {value!r} is not "
                             f"{'five positive factors' if want == 5 else 'a positive number'}")


def check_kick(kick: dict | None) -> None:
    """Refuse a kick that is not {'t': s >= 0, 'dqd': five finite rad/s}."""
    if kick is None:
        return
    if not isinstance(kick, dict) or set(kick) != {"t", "dqd"}:
        raise ValueError(f"kick: {kick!r} is not {{'t': s, 'dqd': [5 rad/s]}}")
    try:
        dqd, t = np.asarray(kick["dqd"], dtype=float).ravel(), float(kick["t"])
    except (TypeError, ValueError):
        dqd, t = np.zeros(0), float("nan")
    if dqd.size != 5 or not np.all(np.isfinite(dqd)) or not t >= 0:
        raise ValueError(f"kick: {kick!r} needs t >= 0 s and five finite rates, rad/s")


def perturbed(model: ModelParams, cp: ContactParams, contact: str = "nominal",
              perturbation: dict | None = None) -> tuple[ModelParams, ContactParams]:
    """The plant's body and law: the run's, sharpened and/or perturbed.

    Parameters
    ----------
    model : ModelParams
        The run's body.
    cp : ContactParams
        The run's contact law.
    contact : {'nominal', 'sharp'}
        The run's law, or :func:`getup.sim.plant.sharp` of it.
    perturbation : dict, optional
        ``m_scale``, ``I_scale`` (five factors each), ``mu`` (absolute, > 0),
        ``kappa_scale`` (> 0); None: no perturbation.

    Returns
    -------
    model : ModelParams
    cp : ContactParams
    """
    if contact == "sharp":
        cp = sharp(cp)
    elif contact != "nominal":
        raise ValueError(f"contact: {contact!r} is not 'nominal' or 'sharp'")
    p = perturbation or {}
    check_perturbation(p)
    if "m_scale" in p or "I_scale" in p:
        m = tuple(float(v) * s for v, s in zip(model.m, p.get("m_scale", [1.0] * 5)))
        inertia = tuple(float(v) * s for v, s in zip(model.I, p.get("I_scale", [1.0] * 5)))
        model = dataclasses.replace(model, m=m, I=inertia)
    if "mu" in p:
        cp = dataclasses.replace(cp, mu=float(p["mu"]))
    if "kappa_scale" in p:
        cp = dataclasses.replace(cp, kappa=cp.kappa * float(p["kappa_scale"]))
    return model, cp
