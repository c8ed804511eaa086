"""Simulation and Monte-Carlo folders, ``RUN/sim/<label>/`` and ``RUN/sim/mc-<label>/``.

The formats are those of docs/conventions.md (Simulation): a simulation is
``simulation.npz`` (M steps of a fixed step dt) and ``summary.json`` (``getup.sim/1``); a
Monte Carlo is ``results.json`` (``getup.mc/1``). Writers are atomic (:func:`write_folder`);
readers refuse a format they do not know with a :class:`RunFormatError`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from getup.io.names import NLINK
from getup.io.outputs import MONTECARLO, SIMULATION, check_output
from getup.io.records import ConfigError
from getup.io.run_fields import (
    LAW_RANGES,
    RunFormatError,
    SummaryError,
    body_fields,
    check_times,
    load_npz,
    number,
    numbers,
    read_json,
    table,
)
from getup.io.runs import json_default, write_folder

SIM_FORMAT = "getup.sim/1"
MC_FORMAT = "getup.mc/1"
ARRAYS = ("t", "q", "qd", "u", "u_ff", "q_ref", "fc", "foot")
MUJOCO_ARRAYS = ("mj_qpos", "mj_qvel", "foot_pose")
"""The further arrays of a MuJoCo simulation (``plant.engine`` "mujoco"), M + 1 rows each:
MuJoCo's qpos and qvel, and the sole frame's [x, z, pitch]."""
SUMMARY_KEYS = ("format", "run", "controller", "plant", "perturbation", "duration", "success",
                "fall", "max_error", "final_error", "final_rate", "divergence_t", "saturated",
                "touches_outside_F", "wall_s", "provenance")
MC_KEYS = ("format", "run", "controller", "n", "seed", "kick", "success_rate", "ci95",
           "success_rate_recoverable", "samples", "wall_s", "provenance")


def shapes(M: int) -> dict[str, tuple[int, ...]]:
    """Shapes of the ``simulation.npz`` arrays for M steps."""
    return {"t": (M + 1,), "q": (M + 1, NLINK), "qd": (M + 1, NLINK), "u": (M, NLINK),
            "u_ff": (M, NLINK), "q_ref": (M + 1, NLINK), "fc": (M, NLINK, 2), "foot": (M, 3)}


def dumps(obj: Any) -> str:
    """JSON text with NumPy values converted and NaN or infinities written as null."""
    def clean(v: Any) -> Any:
        if isinstance(v, float) and not np.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, list | tuple):
            return [clean(x) for x in v]
        return v
    return json.dumps(clean(json.loads(json.dumps(obj, default=json_default))), indent=2)


def check_label(label: str | None) -> None:
    """Refuse a label that is not one folder name under ``RUN/sim``.

    Parameters
    ----------
    label : str or None
        The simulation's folder name (None: the controller's name).

    Raises
    ------
    ConfigError
        ``field="label"`` (a ValueError).
    """
    if label is not None and (not label or Path(label).name != label or label in (".", "..")):
        raise ConfigError(f"{label!r} is not a folder name", field="label")


def _check_mujoco(M: int, arrays: dict[str, np.ndarray], error: type) -> None:
    """The MuJoCo arrays present have M + 1 rows (foot_pose three columns)."""
    for key in MUJOCO_ARRAYS:
        if key in arrays:
            shape = np.shape(arrays[key])
            if len(shape) != 2 or shape[0] != M + 1 or (key == "foot_pose" and shape[1] != 3):
                raise error(f"simulation.npz: {key} has shape {shape}, expected "
                            f"({M + 1}, {'3' if key == 'foot_pose' else 'n'})")


def write_simulation(folder: str | Path, summary: dict, arrays: dict[str, np.ndarray],
                     files: dict[str, str] | None = None, *, force: bool = False) -> Path:
    """Write ``simulation.npz`` and ``summary.json`` into ``folder``, atomically.

    A MuJoCo simulation also gives :data:`MUJOCO_ARRAYS` and, in ``files``, its
    ``model.xml`` (file name -> text, written beside them).

    Parameters
    ----------
    folder : str or Path
        ``RUN/sim/<label>``; it may not exist, or be empty (:func:`getup.io.outputs.check_output`).
    force : bool
        Replace an earlier simulation there (never a Monte Carlo or a folder holding files
        getup did not write).
    summary : dict
        Every key of :data:`SUMMARY_KEYS` (``format`` is set here).
    arrays : dict of str to ndarray
        The arrays of :data:`ARRAYS` in the shapes of :func:`shapes`, SI units.

    Raises
    ------
    ValueError
        A missing key or a wrongly shaped array (nothing is written).
    RunDestinationError
        ``folder`` may not be written (:func:`getup.io.outputs.check_output`).
    """
    folder = check_output(folder, SIMULATION, force=force)
    summary = {**summary, "format": SIM_FORMAT}
    missing = [k for k in SUMMARY_KEYS if k not in summary]
    if missing:
        raise ValueError(f"simulation summary is missing {', '.join(missing)}")
    M = len(arrays["u"])
    for key, shape in shapes(M).items():
        if np.shape(arrays[key]) != shape:
            raise ValueError(f"simulation.npz: {key} has shape {np.shape(arrays[key])}, "
                             f"expected {shape}")
    _check_mujoco(M, arrays, ValueError)
    keys = ARRAYS + tuple(k for k in MUJOCO_ARRAYS if k in arrays)

    def fill(tmp: Path) -> None:
        np.savez(tmp / "simulation.npz", **{k: np.asarray(arrays[k], dtype=float)
                                            for k in keys})
        (tmp / "summary.json").write_text(dumps(summary))
        for name, text in (files or {}).items():
            (tmp / name).write_text(text)

    return write_folder(folder, fill)


def write_montecarlo(folder: str | Path, results: dict,
                     samples: dict[str, Any] | None = None, *, force: bool = False) -> Path:
    """Write a Monte Carlo's ``results.json`` into ``folder``, atomically.

    ``samples`` optionally maps a sample folder name to its (summary, arrays), written as
    ``samples/<name>/`` simulation folders.

    Parameters
    ----------
    folder : str or Path
        The Monte-Carlo folder, ``RUN/sim/mc-<label>``.
    results : dict
        The ``getup.mc/1`` results (docs/conventions.md); ``format`` is set here.
    samples : dict, optional
        Sample folder name -> (summary, arrays), as :func:`write_simulation` takes them.
    force : bool
        Replace an earlier Monte Carlo there (never a simulation or a folder holding files
        getup did not write).

    Returns
    -------
    Path
        The folder written.
    """
    folder = check_output(folder, MONTECARLO, force=force)
    results = {**results, "format": MC_FORMAT}
    missing = [k for k in MC_KEYS if k not in results]
    if missing:
        raise ValueError(f"Monte Carlo results are missing {', '.join(missing)}")

    def fill(tmp: Path) -> None:
        (tmp / "results.json").write_text(dumps(results))
        for name, (summary, arrays) in (samples or {}).items():
            write_simulation(tmp / "samples" / name, summary, arrays)

    return write_folder(folder, fill)


def _json(path: Path, fmt: str) -> dict:
    data = read_json(path)
    if not isinstance(data, dict) or data.get("format") != fmt:
        found = data.get("format") if isinstance(data, dict) else None
        raise RunFormatError(f"{path}: unknown format {found!r} (this getup reads {fmt!r})")
    missing = [k for k in (SUMMARY_KEYS if fmt == SIM_FORMAT else MC_KEYS) if k not in data]
    if missing:
        raise RunFormatError(f"{path}: missing keys {', '.join(missing)}")
    return data


def _optional(where: str, value: Any, lo: float | None = None) -> None:
    """A number (>= lo) or null (a quantity a simulation that ended early may lack)."""
    if value is not None:
        number(where, value, lo)


def _fall(where: str, value: Any) -> None:
    if value is None:
        return
    if not isinstance(value, dict) or not isinstance(value.get("kind"), str):
        raise SummaryError(f"summary.json: {where}: expected null or an object with a kind, "
                           f"got {value!r}")
    _optional(f"{where}.t", value.get("t"), 0.0)


def _check_sim_summary(s: dict) -> None:
    """Refuse a ``getup.sim/1`` summary whose entries a reader cannot use (naming the field)."""
    if not isinstance(s["run"], str) or not s["run"]:
        raise SummaryError(f"summary.json: run: expected the run folder's path, got {s['run']!r}")
    for key in ("controller", "plant"):
        if not isinstance(s[key], dict):
            raise SummaryError(f"summary.json: {key}: expected an object, got {s[key]!r}")
    if not isinstance(s["controller"].get("kind"), str):
        raise SummaryError(f"summary.json: controller.kind: expected a string, got "
                           f"{s['controller'].get('kind')!r}")
    plant = s["plant"]
    number("plant.dt", plant.get("dt"), 0.0, strict_lo=True)
    if plant.get("engine", "getup") == "getup":
        body_fields(plant.get("model"), "plant.model")
        table("plant.contact", plant.get("contact"), LAW_RANGES)
    number("duration", s["duration"], 0.0)
    if not isinstance(s["success"], bool):
        raise SummaryError(f"summary.json: success: expected true or false, got {s['success']!r}")
    _fall("fall", s["fall"])
    for key in ("max_error", "final_error", "final_rate", "divergence_t", "saturated"):
        _optional(key, s[key], 0.0)
    touches = s["touches_outside_F"]
    if not isinstance(touches, list) or any(isinstance(i, bool) or not isinstance(i, int)
                                            for i in touches):
        raise SummaryError(f"summary.json: touches_outside_F: expected a list of contact "
                           f"numbers, got {touches!r}")


def read_simulation(folder: str | Path) -> tuple[dict, dict[str, np.ndarray]]:
    """A simulation folder's summary and arrays (shapes of :func:`shapes`).

    Raises
    ------
    RunFormatError
        A missing, truncated or corrupted file (or a folder in its place), an unknown
        format, a summary entry out of range (naming it), wrongly shaped or non-numeric
        arrays, a time axis that does not start at 0 and strictly increase.
    """
    folder = Path(folder)
    summary = _json(folder / "summary.json", SIM_FORMAT)
    _check_sim_summary(summary)
    npz = folder / "simulation.npz"
    arrays = load_npz(npz)
    for key in ARRAYS:
        if key not in arrays:
            raise RunFormatError(f"{npz}: array {key!r} is missing")
    M = len(arrays["u"])
    for key, shape in shapes(M).items():
        if arrays[key].shape != shape:
            raise RunFormatError(f"{folder}: {key} has shape {arrays[key].shape}, "
                                 f"expected {shape}")
    if not np.all(np.isfinite(arrays["t"])):
        raise RunFormatError(f"{npz}: array 't' holds non-finite values")
    check_times(f"{npz.name}: t", arrays["t"])
    _check_mujoco(M, arrays, RunFormatError)
    if (summary.get("plant") or {}).get("engine") == "mujoco":
        missing = [k for k in MUJOCO_ARRAYS if k not in arrays]
        if missing or not (folder / "model.xml").is_file():
            raise RunFormatError(f"{folder}: a MuJoCo simulation without "
                                 f"{', '.join(missing + ['model.xml'][:not missing or 1])}")
    return summary, arrays


def read_montecarlo(folder: str | Path) -> dict:
    """A Monte Carlo folder's ``results.json``.

    Raises
    ------
    RunFormatError
        As :func:`read_simulation`: a missing or corrupted file, an unknown format, an
        entry a reader cannot use (the samples, rates, intervals), naming it.
    """
    path = Path(folder) / "results.json"
    r = _json(path, MC_FORMAT)
    try:
        if not isinstance(r["controller"], dict) or not isinstance(r["controller"].get("kind"),
                                                                   str):
            raise SummaryError("controller: expected an object with a kind")
        for key in ("n", "seed"):
            if isinstance(r[key], bool) or not isinstance(r[key], int) or r[key] < 0:
                raise SummaryError(f"{key}: expected an integer >= 0, got {r[key]!r}")
        number("kick", r["kick"], 0.0)
        for key in ("success_rate", "success_rate_recoverable"):
            _optional(key, r[key], 0.0)
        numbers("ci95", r["ci95"], 2, 0.0, 1.0)
        if not isinstance(r["samples"], list):
            raise SummaryError(f"samples: expected a list, got {r['samples']!r}")
        for i, sample in enumerate(r["samples"]):
            _check_sample(f"samples[{i}]", sample)
    except SummaryError as exc:
        text = str(exc).removeprefix("summary.json: ")
        raise RunFormatError(f"{path}: {text}") from None
    return r


def _check_sample(where: str, sample: Any) -> None:
    if not isinstance(sample, dict) or not isinstance(sample.get("success"), bool):
        raise SummaryError(f"{where}: expected an object with success true or false")
    _fall(f"{where}.fall", sample.get("fall"))
    for key in ("max_error", "final_error"):
        _optional(f"{where}.{key}", sample.get(key), 0.0)
    pert = sample.get("perturbation")
    if not isinstance(pert, dict):
        raise SummaryError(f"{where}.perturbation: expected an object, got {pert!r}")
    trace = sample.get("error_trace")
    if trace is not None:
        if not isinstance(trace, dict):
            raise SummaryError(f"{where}.error_trace: expected an object, got {trace!r}")
        number(f"{where}.error_trace.dt", trace.get("dt"), 0.0, strict_lo=True)
        values = trace.get("max_error")
        if not isinstance(values, list) or any(v is not None and (isinstance(v, bool) or
                                                                  not isinstance(v, int | float))
                                                for v in values):
            raise SummaryError(f"{where}.error_trace.max_error: expected a list of numbers")
