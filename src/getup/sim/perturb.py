"""What a simulation's plant may differ in from the run: a sharper law, a perturbation, a kick.

Refused with :class:`~getup.io.records.ConfigError` naming the argument and key: an unknown
law, an unknown perturbation key, a scale list not of five positive factors, a kick that is
not {'t': s >= 0, 'dqd': five rad/s}.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from getup.io.records import ConfigError
from getup.model.params import ContactParams, ModelParams
from getup.sim.plant import sharp

PERTURBATION_KEYS = ("m_scale", "I_scale", "mu", "kappa_scale")
"""What a perturbation may change (:func:`perturbed`)."""
LAWS = ("nominal", "sharp")
"""The plant's contact laws: the run's, or :func:`getup.sim.plant.sharp` of it."""


def check_contact(contact: str) -> None:
    """Refuse a contact law that is not one of :data:`LAWS` (ConfigError of ``contact``)."""
    if not isinstance(contact, str) or contact not in LAWS:
        raise ConfigError(f"{contact!r} is not one of {', '.join(LAWS)}", field="contact")


def check_perturbation(p: dict) -> None:
    """Refuse an unknown key, a scale list not of five positive factors, a bad number."""
    if not isinstance(p, dict):
        raise ConfigError(f"perturbation: expected a dict of {', '.join(PERTURBATION_KEYS)}, "
                          f"got {p!r}")
    for key, value in p.items():
        if key not in PERTURBATION_KEYS:
            raise ConfigError(f"perturbation.{key}: unknown (known: "
                              f"{', '.join(PERTURBATION_KEYS)})")
        try:
            values = np.asarray(value, dtype=float).ravel()
        except (TypeError, ValueError):
            values = np.zeros(0)
        want = 5 if key in ("m_scale", "I_scale") else 1
        if values.size != want or not np.all(np.isfinite(values)) or not np.all(values > 0):
            raise ConfigError(f"perturbation.{key}: {value!r} is not "
                              f"{'five positive factors' if want == 5 else 'a positive number'}")


def check_kick(kick: dict | None) -> None:
    """Refuse a kick that is not {'t': s >= 0, 'dqd': five finite rad/s}."""
    if kick is None:
        return
    if not isinstance(kick, dict) or set(kick) != {"t", "dqd"}:
        raise ConfigError(f"kick: {kick!r} is not {{'t': s, 'dqd': [5 rad/s]}}")
    try:
        dqd, t = np.asarray(kick["dqd"], dtype=float).ravel(), float(kick["t"])
    except (TypeError, ValueError):
        dqd, t = np.zeros(0), float("nan")
    if dqd.size != 5 or not np.all(np.isfinite(dqd)) or not t >= 0:
        raise ConfigError(f"kick: {kick!r} needs t >= 0 s and five finite rates, rad/s")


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
    check_contact(contact)
    if contact == "sharp":
        cp = sharp(cp)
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
