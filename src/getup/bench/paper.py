"""The paper's Table II and the bench's defaults, as data (``getup/data/bench.toml``).

:func:`load_bench_data` reads the default columns, the paper's numbers cell by cell and
the columns and margins its claims are judged with.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from getup.io.records import ConfigError, build, data_path, read_toml, spec


@dataclass(frozen=True)
class PaperCell:
    """One cell of the paper's Table II: IPOPT iterations and CPU seconds per stage."""

    status: str = spec(choices=("solved", "failed"), default="solved")
    iterations: tuple[int, ...] = spec(0, 1e6, default=())
    seconds: tuple[float, ...] = spec(0.0, 1e6, unit="s", default=())

    def validate(self, prefix: str = "") -> None:
        """A solved cell has as many seconds as iterations (>= 1); a failed one none."""
        n = len(self.iterations)
        if self.status == "solved" and (n == 0 or n != len(self.seconds)):
            raise ConfigError(f"{prefix}iterations, seconds: need one of each per stage")
        if self.status == "failed" and (n or self.seconds):
            raise ConfigError(f"{prefix}a failed cell has no iterations or seconds")

    def record(self) -> dict[str, Any]:
        """The cell's ``paper`` entry; a failed cell has null numbers."""
        solved = self.status == "solved"
        return {"status": self.status,
                "iterations": list(self.iterations) if solved else None,
                "seconds": list(self.seconds) if solved else None}


@dataclass(frozen=True)
class Claims:
    """The ``[claims]`` table of bench.toml: the paper's columns its claims compare.

    Attributes
    ----------
    embedded, augmented : str
        Scheme E and scheme A with all contacts, one stage (E:F:1S, A:F:1S).
    one_stage, two_stage : str
        A, F+C with one and with two stages (A:F+C:1S, A:F+C:2S).
    time_reduction, iteration_reduction : float
        The smallest reductions of 2S against 1S the paper reports (78 % of the time,
        74 % of the dynamic-stage iterations).
    same_objective : float
        Relative objective difference within which two columns end at the same trajectory.
    ours : str
        getup's default strategy, judged against the paper's claim made on every task
        ('' to leave that row out).
    ours_time_ratio : float
        Its largest whole-run time as a fraction of ``one_stage``'s, on every task.
    ours_fine_iterations : int
        Its largest number of iterations in the final (fine-grid) stage.
    """

    embedded: str = spec()
    augmented: str = spec()
    one_stage: str = spec()
    two_stage: str = spec()
    time_reduction: float = spec(0.0, 1.0)
    iteration_reduction: float = spec(0.0, 1.0)
    same_objective: float = spec(0.0, 1.0)
    ours: str = spec(default="")
    ours_time_ratio: float = spec(0.0, 1.0, strict_lo=True, default=0.25)
    ours_fine_iterations: int = spec(1, 100000, default=100)


@dataclass(frozen=True)
class Columns:
    """The ``columns`` of bench.toml: the bench's default strategies, FORCES:CONTACTS:STAGES."""

    columns: tuple[str, ...] = spec()


@dataclass(frozen=True)
class BenchData:
    """``getup/data/bench.toml``: the default columns, the paper's numbers and claims."""

    columns: tuple[str, ...]
    paper: Mapping[tuple[str, str], PaperCell]
    setup: Mapping[str, str]
    claims: Claims


def load_bench_data(path: str | Path | None = None) -> BenchData:
    """Read the default columns and Table II (keyed by (task, column key)).

    Raises
    ------
    ConfigError
        A malformed file or paper cell.
    """
    path = Path(path) if path is not None else data_path("bench.toml")
    table = read_toml(path)
    columns = build(Columns, {k: table[k] for k in ("columns",) if k in table},
                    prefix=f"{path.name}: ").columns
    paper = {(task, key): build(PaperCell, cell, prefix=f"{path.name}: paper.{task}.{key}: ")
             for task, row in table.get("paper", {}).items() for key, cell in row.items()}
    if "claims" not in table:
        raise ConfigError(f"{path.name}: claims: missing table")
    claims = build(Claims, table["claims"], prefix=f"{path.name}: claims.")
    keys = sorted({key for _, key in paper})
    for name in ("embedded", "augmented", "one_stage", "two_stage"):
        if getattr(claims, name) not in keys:
            raise ConfigError(f"{path.name}: claims.{name}: {getattr(claims, name)!r} is not "
                              f"a column of the paper's table ({', '.join(keys)})")
    return BenchData(columns, paper, dict(table.get("paper_setup", {})), claims)
