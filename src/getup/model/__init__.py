"""The physics of the planar humanoid: parameters, kinematics, dynamics, contact law, foot.

Symbolic (CasADi) expressions of one state, written once and used by the transcription,
the initial guesses, the equilibrium poses and the simulator. Imports only :mod:`getup.io`.

Its public names (loaded on first use, :mod:`getup._lazy`): the body and the contact law
(:class:`ModelParams`, :class:`ContactParams`, their loaders) and the static balance of a pose.
"""

from __future__ import annotations

from getup._lazy import lazy_names

_API = {
    "getup.model.params": ("ModelParams", "ContactParams", "load_model", "load_contact"),
    "getup.model.balance": ("Balance", "unbalanced"),
}
"""The modules of the public names, and the names each defines."""

__all__ = sorted(name for names in _API.values() for name in names)

__getattr__, __dir__ = lazy_names(__name__, _API)
