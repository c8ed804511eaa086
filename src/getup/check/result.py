"""One row of ``getup check``: a worst value against its tolerance."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class CheckResult:
    """One check: its worst value, its tolerance and unit.

    Attributes
    ----------
    name : str
        The row's name, e.g. ``"dynamic defect (6b)"``.
    worst : float
        The worst value over the run, in ``unit``; the row holds when ``worst <= tol``.
    tol : float
        The largest allowed ``worst``, in ``unit``.
    unit : str
        Unit of ``worst`` and ``tol`` (``"N m"``, ``"rad"`` ...).
    info : bool
        Information only: reported, never failing (:attr:`ok` is True whatever ``worst``).
    detail : str
        A short note printed after the row (e.g. the range of the centre of pressure).
    """

    name: str
    worst: float
    tol: float
    unit: str
    info: bool = False
    detail: str = ""

    @property
    def within(self) -> bool:
        """``worst <= tol``, for information rows too."""
        return bool(self.worst <= self.tol)

    @property
    def ok(self) -> bool:
        """The row passes: within its tolerance, or information only."""
        return self.info or self.within

    def line(self) -> str:
        """One line for the terminal: ``ok``, ``FAIL`` or ``info``, the values, the detail."""
        mark = "info" if self.info else ("ok  " if self.ok else "FAIL")
        text = (f"{mark} {self.name:26s} worst {self.worst:10.3e} {self.unit:5s} "
                f"(tolerance {self.tol:.0e})")
        if self.info and not self.within:
            text += " outside, not judged"
        return f"{text}  {self.detail}" if self.detail else text
