"""What a run folder's files must hold, checked once for every reader (docs/conventions.md).

:func:`read_json` and :func:`load_npz` read a file or say in one line why they cannot.
:func:`check_summary` judges the entries of ``summary.json`` that any reader uses (the
horizon, the poses, the body, the contact law, the set F, the stages, the bounds and
margins), :func:`check_times` a time axis, :func:`check_multipliers` the arrays of
``multipliers.npz``. Each refusal is a :class:`RunFormatError` (a :class:`SummaryError`
for ``summary.json``) that names the file and the field. ``getup check`` builds its own
records from the same checks (it shares this reader, not the planner's code).
"""

from __future__ import annotations

import json
import math
import zipfile
import zlib
from pathlib import Path
from typing import Any

import numpy as np

from getup.io.names import NLINK


class RunFormatError(ValueError):
    """A run folder that is missing, corrupted or of a format this reader does not know."""


class SummaryError(RunFormatError):
    """A ``summary.json`` entry a reader cannot use; the message names it."""


def load_npz(path: Path, numeric: bool = True) -> dict[str, np.ndarray]:
    """The arrays of an ``.npz`` file (as floats when ``numeric``), or RunFormatError for a
    missing, truncated, pickled or otherwise unreadable one (a folder in its place too)."""
    try:
        with np.load(path, allow_pickle=False) as data:
            return {k: np.asarray(data[k], dtype=float) if numeric else np.asarray(data[k])
                    for k in data.files}
    except FileNotFoundError:
        raise RunFormatError(f"{path.parent}: no {path.name}") from None
    except IsADirectoryError:
        raise RunFormatError(f"{path}: is a folder, not a .npz file") from None
    except (OSError, ValueError, EOFError, KeyError, TypeError, zipfile.BadZipFile,
            zlib.error) as exc:
        raise RunFormatError(f"{path}: not a readable .npz file ({exc})") from None


def read_json(path: Path) -> Any:
    """The JSON of ``path``, or RunFormatError naming it: missing, a folder, unreadable,
    not UTF-8, or not JSON."""
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise RunFormatError(f"{path.parent}: no {path.name}") from None
    except IsADirectoryError:
        raise RunFormatError(f"{path}: is a folder, not a JSON file") from None
    except OSError as exc:
        raise RunFormatError(f"{path}: cannot read ({exc.strerror or exc})") from None
    except (json.JSONDecodeError, UnicodeDecodeError, RecursionError) as exc:
        raise RunFormatError(f"{path}: corrupted JSON ({exc})") from None


BODY_RANGES = {  # field: (low, high, low is strict, length or None)
    "a": (0.0, 5.0, True, NLINK), "c": (0.0, 5.0, False, NLINK), "m": (0.0, 1000.0, True, NLINK),
    "I": (0.0, 100.0, False, NLINK), "h0": (0.0, 0.5, True, None), "a0f": (0.0, 1.0, True, None),
    "a0b": (0.0, 1.0, True, None), "g": (0.0, 100.0, False, None),
}
"""``summary["model"]``: the body's fields and their ranges (those of data/model.toml)."""
LAW_RANGES = {"kappa": (0.0, 1e9, True, None), "f0": (0.0, 1e6, True, None),
              "xdot_hat": (0.0, 100.0, True, None), "mu": (0.0, 10.0, False, None)}
"""``summary["contact"]``: the contact law's fields and their ranges."""
MARGIN_RANGES = {"cop_margin": (0.0, 0.5, False, None), "friction": (0.0, 1.0, True, None),
                 "fn_min": (0.0, 1e5, False, None), "clearance": (0.0, 1.0, False, None),
                 "approach_speed": (0.0, 100.0, False, None),
                 "approach_height": (0.0, 10.0, True, None), "torque": (0.0, 1.0, True, None),
                 "N": (0.0, 1e6, False, None), "contact_friction": (0.0, 1.0, True, None),
                 "contact_friction_floor": (0.0, 1e5, False, None),
                 "goal_box": (0.0, 10.0, False, None), "rest_gap": (0.0, 1.0, False, None),
                 "rest_fn_min": (0.0, 1e5, False, None),
                 "rest_cop_margin": (0.0, 0.5, False, None),
                 "cop_load": (0.0, 1.0, True, None)}
"""``summary["margins"]``: a margin set's numeric fields and their ranges."""
MARGIN_DEFAULTS = {"approach_speed": 0.0, "approach_height": 0.05, "torque": 1.0, "N": 0.0,
                   "contact_friction": 1.0, "contact_friction_floor": 0.0, "goal_box": 0.0,
                   "rest_gap": 0.0, "rest_fn_min": 0.0, "rest_cop_margin": 0.0,
                   "cop_load": 1.0}
"""Margin fields a set may leave out (no landing-speed limit, the full torque limits)."""
BOUND_KEYS = ("q_min", "q_max", "qd_max", "u_max")


def number(where: str, value: Any, lo: float | None = None, hi: float | None = None,
           strict_lo: bool = False) -> float:
    """A finite number in [lo, hi] (or (lo, hi] with ``strict_lo``), else :class:`SummaryError`.

    Parameters
    ----------
    where : str
        The field, for the message (e.g. ``"model.h0"``).
    value : Any
        The value read from summary.json; a bool is refused.
    lo, hi : float, optional
        Bounds; None: unbounded on that side.
    strict_lo : bool
        Exclude ``lo`` itself.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise SummaryError(f"summary.json: {where}: expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise SummaryError(f"summary.json: {where}: must be finite, got {value!r}")
    low = lo is not None and (value <= lo if strict_lo else value < lo)
    if low or (hi is not None and value > hi):
        left = "(" if strict_lo else "["
        lo_s, hi_s = ("-inf" if lo is None else f"{lo:g}"), ("inf" if hi is None else f"{hi:g}")
        raise SummaryError(f"summary.json: {where}: {value:g} is outside the allowed range "
                           f"{left}{lo_s}, {hi_s}]")
    return value


def numbers(where: str, value: Any, length: int, lo: float | None = None,
            hi: float | None = None, strict_lo: bool = False) -> tuple[float, ...]:
    """A list of ``length`` numbers, each as :func:`number` (entry i named ``where[i]``)."""
    if not isinstance(value, (list, tuple)) or len(value) != length:
        raise SummaryError(f"summary.json: {where}: expected a list of {length} numbers, "
                           f"got {value!r}")
    return tuple(number(f"{where}[{i}]", v, lo, hi, strict_lo) for i, v in enumerate(value))


def known_keys(section: str, value: Any, known) -> None:
    """Refuse ``value`` unless it is an object whose keys are all in ``known``."""
    if not isinstance(value, dict):
        raise SummaryError(f"summary.json: {section}: expected an object, got {value!r}")
    for key in value:
        if key not in known:
            raise SummaryError(f"summary.json: {section}.{key}: unknown field "
                               f"(known: {', '.join(known)})")


def table(section: str, value: Any, ranges: dict) -> dict[str, Any]:
    """The fields of an object with exactly the keys of ``ranges``, each range-checked."""
    known_keys(section, value, ranges)
    out = {}
    for key, (lo, hi, strict, length) in ranges.items():
        if key not in value:
            raise SummaryError(f"summary.json: {section}.{key}: missing")
        where = f"{section}.{key}"
        out[key] = (numbers(where, value[key], length, lo, hi, strict) if length
                    else number(where, value[key], lo, hi, strict))
    return out


def body_fields(value: Any, section: str = "model") -> dict[str, Any]:
    """The body of ``summary[section]``; each COM must lie on its link (c_i <= a_i)."""
    out = table(section, value, BODY_RANGES)
    for i, (ai, ci) in enumerate(zip(out["a"], out["c"])):
        if ci > ai:
            raise SummaryError(f"summary.json: {section}.c[{i}]: {ci:g} m exceeds the link "
                               f"length a[{i}] = {ai:g} m")
    return out


def margin_fields(value: Any) -> dict[str, Any] | None:
    """The margin set of ``summary["margins"]`` (defaults filled in), None if absent or null."""
    if value is None:
        return None
    if not isinstance(value, dict):
        raise SummaryError(f"summary.json: margins: expected an object or null, got {value!r}")
    rest = {**MARGIN_DEFAULTS, **{k: v for k, v in value.items() if k not in ("name", "cop")}}
    fields = table("margins", rest, MARGIN_RANGES)
    name, cop = value.get("name"), value.get("cop")
    if not isinstance(name, str):
        raise SummaryError(f"summary.json: margins.name: expected a string, got {name!r}")
    if cop not in ("paper", "exact"):
        raise SummaryError(f"summary.json: margins.cop: expected 'paper' or 'exact', "
                           f"got {cop!r}")
    return {"name": name, "cop": cop, **fields}


def bound_fields(value: Any) -> dict[str, Any]:
    """``summary["bounds"]``: q_min, q_max (5, rad), qd_max (rad/s), u_max (5, N m), each
    optional (q_min and q_max together), other keys refused."""
    known_keys("bounds", value, BOUND_KEYS)
    if ("q_min" in value) != ("q_max" in value):
        raise SummaryError("summary.json: bounds: q_min and q_max come together")
    out: dict[str, Any] = {}
    for key in ("q_min", "q_max"):
        if key in value:
            out[key] = numbers(f"bounds.{key}", value[key], NLINK)
    if "qd_max" in value:
        out["qd_max"] = number("bounds.qd_max", value["qd_max"], 0.0, 1e3, strict_lo=True)
    if "u_max" in value:
        out["u_max"] = numbers("bounds.u_max", value["u_max"], NLINK, 0.0, 1e5, True)
    return out


def active_contacts(value: Any) -> tuple[int, ...]:
    """The set F of ``summary["active_contacts"]``: distinct integers in 1..5."""
    if not isinstance(value, list) or any(isinstance(i, bool) or not isinstance(i, int)
                                          or not 1 <= i <= 5 for i in value) \
            or len(set(value)) != len(value):
        raise SummaryError(f"summary.json: active_contacts: expected distinct contact "
                           f"numbers in 1..5, got {value!r}")
    return tuple(value)


T_MAX = 60.0
"""The longest horizon, s, of a task (:class:`getup.io.task.Task`) and so of a run."""


def horizon(value: Any) -> float:
    """The horizon T of ``summary["T"]``, s: a finite number in (0, :data:`T_MAX`]."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not (math.isfinite(value) and value > 0):
        raise SummaryError(f"summary.json: T: {value!r} is not a positive number of seconds")
    if value > T_MAX:
        raise SummaryError(f"summary.json: T: {value:g} is outside the allowed range "
                           f"(0, {T_MAX:g}] s")
    return float(value)


def final_dynamic(stages: Any) -> bool:
    """True when the final stage modelled the full dynamics, False when pseudo-static."""
    if stages is not None and not isinstance(stages, list):
        raise SummaryError(f"summary.json: stages: expected a list, got {stages!r}")
    for i, entry in enumerate(stages or []):
        if not isinstance(entry, dict):
            raise SummaryError(f"summary.json: stages[{i}]: expected an object, got {entry!r}")
    last = (stages or [{}])[-1]
    model = last.get("model", "dynamic")
    if model not in ("dynamic", "static"):
        raise SummaryError(f"summary.json: stages[-1].model: expected 'dynamic' or 'static', "
                           f"got {model!r}")
    return model == "dynamic"


def _kind(where: str, value: Any, kind: type | tuple[type, ...], what: str) -> None:
    if (isinstance(value, bool) and kind is not bool) or not isinstance(value, kind):
        raise SummaryError(f"summary.json: {where}: expected {what}, got {value!r}")


def check_summary(s: dict) -> None:
    """Refuse a summary (every key of the format present) whose entries a reader cannot use.

    Raises
    ------
    SummaryError
        Naming the field: the task's name, the poses, T, the strategy, the set F, the law,
        the body, the weights, the stages, the totals, the provenance, and, when present,
        the margins, bounds and goal tolerance.
    """
    _kind("task", s["task"], str, "a task name")
    for key in ("q_start", "q_goal"):
        numbers(key, s[key], NLINK)
    horizon(s["T"])
    _kind("strategy", s["strategy"], dict, "an object")
    for key in ("forces", "contacts", "stages"):
        _kind(f"strategy.{key}", s["strategy"].get(key), str, "a string")
    active_contacts(s["active_contacts"])
    table("contact", s["contact"], LAW_RANGES)
    body_fields(s["model"])
    for key in ("weights", "provenance"):
        _kind(key, s[key], dict, "an object")
    final_dynamic(s["stages"])
    _kind("success", s["success"], bool, "true or false")
    if isinstance(s["iterations"], bool) or not isinstance(s["iterations"], int) \
            or s["iterations"] < 0:
        raise SummaryError(f"summary.json: iterations: expected an integer >= 0, "
                           f"got {s['iterations']!r}")
    number("wall_s", s["wall_s"], 0.0)
    margin_fields(s.get("margins"))
    if "bounds" in s:
        bound_fields(s["bounds"])
    if "goal_tol" in s:
        number("goal_tol", s["goal_tol"], 0.0)


def check_times(where: str, t: np.ndarray, T: float | None = None) -> None:
    """Refuse a time axis that does not start at 0, strictly increase (and end at ``T``).

    Parameters
    ----------
    where : str
        The file and array, for the message (``trajectory.npz: t``).
    t : ndarray, shape (n,)
        Finite times, s.
    T : float, optional
        The horizon the axis must end at (to 1e-6 relative).
    """
    if t.size == 0:
        return
    scale = max(abs(float(t[-1])), 1.0)
    if abs(float(t[0])) > 1e-9 * scale:
        raise RunFormatError(f"{where}: starts at {t[0]:g} s, not 0")
    steps = np.diff(t)
    if steps.size and not np.all(steps > 0):
        k = int(np.argmax(~(steps > 0)))
        raise RunFormatError(f"{where}: does not strictly increase (t[{k + 1}] = "
                             f"{t[k + 1]:g} s after t[{k}] = {t[k]:g} s)")
    if T is not None and abs(float(t[-1]) - T) > 1e-6 * max(T, 1.0):
        raise RunFormatError(f"{where}: ends at {t[-1]:g} s, not at the horizon T = {T:g} s")


MULTIPLIERS_FORMAT = "getup.multipliers/1"
MULTIPLIER_SCALARS = ("T", "h", "weight", "f0")


def check_multipliers(where: str, m: dict[str, np.ndarray], N: int) -> None:
    """Refuse ``multipliers.npz`` arrays (solve/warm.py) of another format or shape.

    Their values may be non-finite (a failed solve's): :func:`finite_multipliers` says so.

    Parameters
    ----------
    where : str
        The file, for the message.
    m : dict of str to ndarray
        Its arrays, as loaded (``rows`` strings, the others numbers).
    N : int
        The run's intervals: ``lam_g`` has N rows.
    """
    fmt = m.get("format")
    if fmt is None or fmt.shape != () or str(fmt) != MULTIPLIERS_FORMAT:
        raise RunFormatError(f"{where}: unknown format {None if fmt is None else str(fmt)!r} "
                             f"(this getup reads {MULTIPLIERS_FORMAT!r})")
    for key in ("lam_g", "rows", *MULTIPLIER_SCALARS):
        if key not in m:
            raise RunFormatError(f"{where}: array {key!r} is missing")
    for key in MULTIPLIER_SCALARS:
        value = m[key]
        if value.shape != () or value.dtype.kind not in "iuf" or not float(value) > 0 \
                or not math.isfinite(float(value)):
            raise RunFormatError(f"{where}: {key} must be a positive number, got {value!r}")
    lam_g, rows = m["lam_g"], m["rows"]
    if rows.ndim != 1 or rows.dtype.kind != "U":
        raise RunFormatError(f"{where}: 'rows' must be a list of row names")
    if lam_g.shape != (N, rows.size):
        raise RunFormatError(f"{where}: 'lam_g' has shape {lam_g.shape}, expected "
                             f"{(N, rows.size)} for N = {N}")
    for key, value in m.items():
        if not key.startswith("lam_"):
            continue
        if value.ndim != (1 if key == "lam_g_extra" else 2) or value.dtype.kind not in "iuf":
            raise RunFormatError(f"{where}: array {key!r} is not a "
                                 f"{'vector' if key == 'lam_g_extra' else 'matrix'} of numbers")


def finite_multipliers(m: dict[str, np.ndarray]) -> bool:
    """Whether every multiplier of ``multipliers.npz`` arrays (checked above) is finite."""
    return all(np.all(np.isfinite(v)) for k, v in m.items() if k.startswith("lam_"))
