"""The decision-vector layout, written down once and addressed by name (opty style).

A layout is a list of named blocks, each a (rows, cols) matrix stored column-major with a
per-row scale: the solver sees ``x`` (dimensionless, O(1)), the physics sees
``scale * x``. For the optimal control problem on N intervals (paper Sec. II-G):

    q   (5, N)      nodes 1..N         (q_0 is the fixed start pose)
    qd  (5, N - 2)  nodes 1..N-2       (qd_0 = qd_(N-1) = qd_N = 0 are fixed)
    u   (5, N - 1)  intervals 1..N-1   (u_0 holds the start pose in static equilibrium)
    fc  (2|F|, N)   intervals 0..N-1   (scheme A only: [ft; fn] of each active contact)

which gives 1485 variables for scheme E and 2485 for scheme A with |F| = 5 at N = 100.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class Block:
    """One named block of the decision vector.

    Attributes
    ----------
    name : str
    rows, cols : int
        Shape of the block as a matrix (e.g. joints x nodes).
    scale : tuple of float
        Physical value of one unit of x, per row.
    """

    name: str
    rows: int
    cols: int
    scale: tuple[float, ...]

    @property
    def size(self) -> int:
        """Number of scalar variables in the block."""
        return self.rows * self.cols


class Layout:
    """An ordered set of :class:`Block`; maps between the flat vector and named matrices.

    Parameters
    ----------
    blocks : list of Block
        In their order in x.

    Attributes
    ----------
    blocks : tuple of Block
    offsets : dict of str to int
        Index in x of each block's first entry.
    size : int
        Length of x.
    by_name : dict of str to Block
    """

    def __init__(self, blocks: list[Block]) -> None:
        self.blocks = tuple(blocks)
        self.offsets: dict[str, int] = {}
        n = 0
        for b in self.blocks:
            if len(b.scale) != b.rows:
                raise ValueError(f"block {b.name}: {len(b.scale)} scales for {b.rows} rows")
            self.offsets[b.name] = n
            n += b.size
        self.size = n
        self.by_name = {b.name: b for b in self.blocks}

    def __contains__(self, name: str) -> bool:
        return name in self.by_name

    def split(self, x, *, physical: bool = True) -> dict:
        """Named (rows, cols) matrices of ``x``.

        Parameters
        ----------
        x : ndarray (size,) or CasADi (size, 1)
            The decision vector (scaled).
        physical : bool
            Multiply each row by its scale (physical units); else return scaled values.

        Returns
        -------
        dict of str to ndarray or CasADi
            One (rows, cols) matrix per block, of the kind of ``x``.
        """
        out = {}
        for b in self.blocks:
            start = self.offsets[b.name]
            chunk = x[start:start + b.size]
            if isinstance(chunk, np.ndarray):
                mat = chunk.reshape((b.cols, b.rows)).T
                out[b.name] = mat * np.asarray(b.scale)[:, None] if physical else mat
            else:
                mat = ca.reshape(chunk, b.rows, b.cols)
                out[b.name] = ca.diag(ca.DM(b.scale)) @ mat if physical else mat
        return out

    def join(self, values: Mapping[str, np.ndarray], *, physical: bool = True) -> np.ndarray:
        """Flat x from named matrices; the inverse of :meth:`split`.

        Parameters
        ----------
        values : mapping of str to array_like
            One (rows, cols) matrix per block; every block must be given.
        physical : bool
            ``values`` are in physical units (divided by the scales); else already scaled.

        Returns
        -------
        ndarray (size,)
            The scaled decision vector.

        Raises
        ------
        ValueError
            If a matrix has the wrong shape.
        """
        parts = []
        for b in self.blocks:
            mat = np.asarray(values[b.name], dtype=float)
            if mat.shape != (b.rows, b.cols):
                raise ValueError(f"block {b.name}: shape {mat.shape}, expected {(b.rows, b.cols)}")
            if physical:
                mat = mat / np.asarray(b.scale)[:, None]
            parts.append(mat.T.ravel())
        return np.concatenate(parts) if parts else np.zeros(0)
