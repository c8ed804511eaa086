"""Physical parameters as data: the humanoid (Table I) and the contact law.

Both are frozen dataclasses loaded from TOML files shipped in ``getup/data``; a user can
point to another file. Every field is range-checked and errors name the field.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from getup.io.names import NLINK
from getup.io.records import ConfigError, build, data_path, expect, read_toml, spec


@dataclass(frozen=True)
class ModelParams:
    """The planar humanoid: five links on a massless foot fixed at ``O0 = (0, h0)``.

    Attributes
    ----------
    a, c, m, I : tuple of 5 floats
        Link length (m), COM distance from the distal joint (m), mass (kg), centroidal
        moment of inertia (kg m^2), links ordered shank, thigh, trunk, upper arm, forearm.
    h0 : float
        Ankle height above the sole, m.
    a0f, a0b : float
        Sole length ahead of / behind the ankle, m.
    g : float
        Gravity, m/s^2 (along -y).
    """

    a: tuple[float, ...] = spec(0.0, 5.0, unit="m", strict_lo=True, length=NLINK)
    c: tuple[float, ...] = spec(0.0, 5.0, unit="m", length=NLINK)
    m: tuple[float, ...] = spec(0.0, 1000.0, unit="kg", strict_lo=True, length=NLINK)
    I: tuple[float, ...] = spec(0.0, 100.0, unit="kg m^2", length=NLINK)
    h0: float = spec(0.0, 0.5, unit="m", strict_lo=True)
    a0f: float = spec(0.0, 1.0, unit="m", strict_lo=True)
    a0b: float = spec(0.0, 1.0, unit="m", strict_lo=True)
    g: float = spec(0.0, 100.0, unit="m/s^2")

    def validate(self, prefix: str = "") -> None:
        """Cross-field checks: each COM lies on its link (``c_i <= a_i``)."""
        for i, (ai, ci) in enumerate(zip(self.a, self.c)):
            if ci > ai:
                raise ConfigError(
                    f"{prefix}c[{i}]: {ci:g} m exceeds the link length a[{i}] = {ai:g} m "
                    f"(allowed range [0, a[{i}]])")

    @property
    def total_mass(self) -> float:
        """Total mass of the five links, kg (the foot is massless)."""
        return float(sum(self.m))

    @property
    def weight(self) -> float:
        """Total weight M g, N."""
        return self.total_mass * self.g


@dataclass(frozen=True)
class ContactParams:
    """Parameters of the smooth penalty contact law (eqs. 3-4, docs/conventions.md).

    Attributes
    ----------
    kappa : float
        Stiffness as the gap y -> -inf, N/m.
    f0 : float
        Normal force at zero gap, N.
    xdot_hat : float
        Reference sliding velocity of the tanh friction, m/s.
    mu : float
        Friction coefficient.
    """

    kappa: float = spec(0.0, 1e9, unit="N/m", strict_lo=True, doc="stiffness as y -> -inf")
    f0: float = spec(0.0, 1e6, unit="N", strict_lo=True, doc="normal force at zero gap")
    xdot_hat: float = spec(0.0, 100.0, unit="m/s", strict_lo=True, doc="reference sliding velocity")
    mu: float = spec(0.0, 10.0, doc="friction coefficient")


def load_model(path: str | Path | None = None, *, field: str | None = None) -> ModelParams:
    """Load :class:`ModelParams` from ``path`` (default: the shipped ``model.toml``).

    Parameters
    ----------
    path : str or Path, optional
        A body file of the form of the shipped one (docs/conventions.md).
    field : str, optional
        The caller's argument that named ``path`` (``model``): errors carry it as their
        ``field``, so that a front end names its own flag.

    Raises
    ------
    ConfigError
        Missing file, malformed TOML, a missing or unknown field, or a value out of range.
    """
    expect(path, (str, os.PathLike), field or "model", "a path to a body .toml file", optional=True)
    path = data_path("model.toml") if path is None else Path(path)
    try:
        return build(ModelParams, read_toml(path), prefix=f"{path.name}: ")
    except ConfigError as exc:
        if field is None or exc.field is not None:
            raise
        raise ConfigError(str(exc), field=field) from None


def _contact_file(path: str | Path | None) -> Path:
    expect(path, (str, os.PathLike), "path", "a path to a contact .toml file", optional=True)
    return data_path("contact.toml") if path is None else Path(path)


def law_names(path: str | Path | None = None) -> list[str]:
    """Names of the contact laws in ``path`` (default: the shipped contact.toml)."""
    return list(read_toml(_contact_file(path)))


def load_contact(name: str = "nominal", path: str | Path | None = None) -> ContactParams:
    """Load a contact law by name: kappa (N/m), f0 (N), xdot_hat (m/s), mu.

    Parameters
    ----------
    name : str
        The law's table in the file: ``nominal`` (the final stage's law) or ``relaxed``
        (the softer law of coarse stages) in the shipped ``contact.toml``.
    path : str or Path, optional
        A contact file of the same form (default the shipped one).

    Returns
    -------
    ContactParams

    Raises
    ------
    ConfigError
        No such set in the file, a missing or unknown field, a value out of range.
    """
    path = _contact_file(path)
    table = read_toml(path)
    if name not in table:
        raise ConfigError(f"{path.name}: no contact law {name!r} (have: {', '.join(table)})")
    return build(ContactParams, table[name], prefix=f"{path.name}: {name}.")
