"""The contact law of docs/conventions.md (paper eqs. 3-4) in NumPy, written from the formula alone.

    fn(y)       = f0 log2(1 + 2^(-kappa y / f0))          N, y the height of the point, m
    ft(y, xdot) = -mu fn(y) tanh(xdot / xdot_hat)         N, xdot its horizontal velocity, m/s

log2(1 + 2^z) = softplus(z ln 2) / ln 2, with softplus(s) = log(1 + e^s) evaluated as
max(s, 0) + log1p(e^-|s|), finite for any s (no overflow deep in the ground).
"""

from __future__ import annotations

import math

import numpy as np

from getup.check.summary import Law


def softplus(s: np.ndarray) -> np.ndarray:
    """log(1 + exp(s)) elementwise, without overflow; same shape as ``s``."""
    s = np.asarray(s, dtype=float)
    return np.maximum(s, 0.0) + np.log1p(np.exp(-np.abs(s)))


def normal_force(y: np.ndarray, law: Law) -> np.ndarray:
    """fn(y) = f0 log2(1 + 2^(-kappa y / f0)), N, elementwise.

    Parameters
    ----------
    y : ndarray, any shape
        Height of the contact point above the ground, m (negative: penetration).
    law : Law
        Uses kappa (N/m) and f0 (N).

    Returns
    -------
    ndarray, shape of ``y``
        fn > 0, N.
    """
    ln2 = math.log(2.0)
    return law.f0 / ln2 * softplus(-law.kappa * np.asarray(y, dtype=float) / law.f0 * ln2)


def tangential_force(y: np.ndarray, xdot: np.ndarray, law: Law) -> np.ndarray:
    """ft(y, xdot) = -mu fn(y) tanh(xdot / xdot_hat), N, elementwise (it opposes sliding).

    Parameters
    ----------
    y, xdot : ndarray, same shape
        Height (m) and horizontal velocity (m/s) of the contact point.
    law : Law
        Uses kappa, f0, xdot_hat (m/s) and mu.

    Returns
    -------
    ndarray, shape of ``y``
        ft, N.
    """
    return -law.mu * normal_force(y, law) * np.tanh(np.asarray(xdot, dtype=float) / law.xdot_hat)
