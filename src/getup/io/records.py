"""Typed, validated data records loaded from TOML.

Every piece of data in getup (model, contact law, task, strategy) is a frozen dataclass
whose fields carry their allowed range in ``metadata``. :func:`build` turns a TOML table
into such a record and raises :class:`ConfigError` naming the offending field.
"""

from __future__ import annotations

import dataclasses
import math
import os
import tomllib
from collections.abc import Mapping
from importlib import resources
from pathlib import Path
from typing import Any, TypeVar, get_args, get_origin, get_type_hints

T = TypeVar("T")


class ConfigError(ValueError):
    """Bad user data: the message names the field, the value and the allowed range.

    Parameters
    ----------
    message : str
        What is wrong, naming the value and what is allowed.
    field : str, optional
        The argument at fault when the error is about one of a function's arguments
        (``forces``, ``stages``, ``overrides`` ...), so that a front end can name it in its
        own words (the command line names its flag); ``str()`` is ``field: message``.
    key : str, optional
        With ``field="overrides"``: the override's key (``weights.qd``).
    overrides : tuple of str
        The override keys behind a bad value of a file: the value's own key (``direct``) or
        those that may have broken a check across fields.
    direct : bool
        The bad value was given by the override ``overrides[0]``, not by the file.
    """

    def __init__(self, message: str, *, field: str | None = None, key: str | None = None,
                 overrides: tuple[str, ...] = (), direct: bool = False) -> None:
        super().__init__(message)
        self.message, self.field, self.key = message, field, key
        self.overrides, self.direct = tuple(overrides), direct

    def __str__(self) -> str:
        head = f"{self.field}: " if self.field else ""
        head += f"{self.key}: " if self.key else ""
        if self.direct:
            tail = " (given as an override)"
        elif self.overrides:
            tail = f" (with the overrides {', '.join(self.overrides)})"
        else:
            tail = ""
        return head + self.message + tail


def spec(lo: float | None = None, hi: float | None = None, *, unit: str = "", doc: str = "",
         strict_lo: bool = False, length: int | None = None,
         choices: tuple[str, ...] | None = None, options: bool = False,
         key: str | None = None, **kwargs: Any) -> Any:
    """Declare a dataclass field with its allowed closed range ``[lo, hi]`` and unit.

    ``strict_lo`` turns the lower bound into an open one (``value > lo``); ``length`` fixes
    the length of a tuple field; ``choices`` lists the allowed strings; ``options`` makes
    the field a table of scalar options, stored as a tuple of (key, value) pairs; ``key`` is
    the field's name in the file when it differs from the attribute's.
    Extra keyword arguments (``default`` ...) go to :func:`dataclasses.field`.

    Parameters
    ----------
    lo, hi : float, optional
        Bounds of the value; None: unbounded on that side.
    unit : str
        Unit shown in range messages, e.g. ``"N"``.
    doc : str
        A description of the field, kept in its metadata.
    strict_lo : bool
        Exclude ``lo`` itself.
    length : int, optional
        The required length of a tuple field.
    choices : tuple of str, optional
        The allowed values of a string field.
    options : bool
        The field is a table of scalar options.
    key : str, optional
        The field's name in the file; None: the attribute's name.
    **kwargs
        Passed to :func:`dataclasses.field`.

    Returns
    -------
    dataclasses.Field
    """
    meta = {"lo": lo, "hi": hi, "unit": unit, "doc": doc, "strict_lo": strict_lo,
            "length": length, "choices": choices, "options": options, "key": key}
    return dataclasses.field(metadata=meta, **kwargs)


def _range_text(meta: Mapping[str, Any]) -> str:
    lo, hi = meta.get("lo"), meta.get("hi")
    left = "(" if meta.get("strict_lo") else "["
    lo_s = "-inf" if lo is None else f"{lo:g}"
    hi_s = "inf" if hi is None else f"{hi:g}"
    unit = f" {meta['unit']}" if meta.get("unit") else ""
    return f"{left}{lo_s}, {hi_s}]{unit}"


def _check_number(name: str, value: Any, meta: Mapping[str, Any]) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ConfigError(f"{name}: expected a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ConfigError(f"{name}: must be finite, got {value!r}")
    lo, hi = meta.get("lo"), meta.get("hi")
    bad_lo = lo is not None and (value <= lo if meta.get("strict_lo") else value < lo)
    bad_hi = hi is not None and value > hi
    if bad_lo or bad_hi:
        raise ConfigError(f"{name}: {value:g} is outside the allowed range {_range_text(meta)}")
    return value


def _options_table(name: str, value: Any) -> tuple[tuple[str, str | int | float], ...]:
    """A TOML table of scalar options as (key, value) pairs in file order."""
    if not isinstance(value, Mapping):
        raise ConfigError(f"{name}: expected a table of options, got {value!r}")
    for key, item in value.items():
        if isinstance(item, bool) or not isinstance(item, str | int | float):
            raise ConfigError(f"{name}.{key}: expected a string or a number, got {item!r}")
    return tuple(value.items())


def _coerce(name: str, value: Any, hint: Any, meta: Mapping[str, Any]) -> Any:
    origin = get_origin(hint)
    if meta.get("options"):
        return _options_table(name, value)
    if hint is float:
        return _check_number(name, value, meta)
    if hint is int:
        if isinstance(value, bool) or not isinstance(value, int):
            bounded = meta.get("lo") is not None or meta.get("hi") is not None
            allowed = f" in {_range_text(meta)}" if bounded else ""
            raise ConfigError(f"{name}: expected an integer{allowed}, got {value!r}")
        _check_number(name, value, meta)
        return value
    if hint is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{name}: expected true or false, got {value!r}")
        return value
    if hint is str:
        if not isinstance(value, str):
            raise ConfigError(f"{name}: expected a string, got {value!r}")
        choices = meta.get("choices")
        if choices and value not in choices:
            raise ConfigError(f"{name}: {value!r} is not one of {', '.join(choices)}")
        return value
    if origin is tuple:
        args = get_args(hint)
        if not isinstance(value, list | tuple):
            raise ConfigError(f"{name}: expected a list, got {value!r}")
        items = list(value)
        if len(args) == 2 and args[1] is Ellipsis:
            length = meta.get("length")
            if length is not None and len(items) != length:
                raise ConfigError(f"{name}: expected {length} values, got {len(items)}")
            return tuple(_coerce(f"{name}[{i}]", v, args[0], meta) for i, v in enumerate(items))
        if len(items) != len(args):
            raise ConfigError(f"{name}: expected {len(args)} values, got {len(items)}")
        return tuple(_coerce(f"{name}[{i}]", v, a, meta)
                     for i, (v, a) in enumerate(zip(items, args)))
    if dataclasses.is_dataclass(hint):
        if not isinstance(value, Mapping):
            raise ConfigError(f"{name}: expected a table, got {value!r}")
        return build(hint, value, prefix=f"{name}.")
    raise TypeError(f"unsupported field type {hint!r} for {name}")


def build(cls: type[T], table: Mapping[str, Any], prefix: str = "") -> T:
    """Build the frozen dataclass ``cls`` from a TOML table, validating every field.

    Parameters
    ----------
    cls : dataclass type
        Its fields' ``metadata`` (see :func:`spec`) give the allowed ranges.
    table : mapping
        The parsed TOML table. Unknown keys and missing required keys are errors.
    prefix : str
        Dotted path of ``table`` inside the file, used in error messages.

    Raises
    ------
    ConfigError
        Naming the field (``prefix + name``) and what is wrong with it.
    """
    if not isinstance(table, Mapping):
        where = prefix.rstrip(". ") or cls.__name__
        raise ConfigError(f"{where}: expected a table, got {table!r}")
    hints = get_type_hints(cls)
    fields = {file_key(f): f for f in dataclasses.fields(cls) if f.init}
    unknown = sorted(set(table) - set(fields))
    if unknown:
        raise ConfigError(f"{prefix}{unknown[0]}: unknown field (known: {', '.join(fields)})")
    values = {}
    for name, f in fields.items():
        if name not in table:
            has_default = (f.default is not dataclasses.MISSING
                           or f.default_factory is not dataclasses.MISSING)
            if has_default:
                continue
            raise ConfigError(f"{prefix}{name}: missing field")
        values[f.name] = _coerce(prefix + name, table[name], hints[f.name], f.metadata)
    obj = cls(**values)
    check = getattr(obj, "validate", None)
    if check is not None:
        check(prefix)
    return obj


def file_key(f: dataclasses.Field) -> str:
    """The name of a record's field in its file (:func:`spec`'s ``key``, else the attribute)."""
    return f.metadata.get("key") or f.name


def read_toml(path: str | Path) -> dict[str, Any]:
    """Parse a TOML file.

    Raises
    ------
    ConfigError
        Naming the file: missing, unreadable (a directory, no permission ...), not UTF-8
        text, or malformed TOML.
    """
    path = Path(path)
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a directory, not a TOML file") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not UTF-8 text (byte {exc.start}), so not a TOML file"
                          ) from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: malformed TOML ({exc})") from None


def expect(value: Any, kind: type | tuple[type, ...], field: str, what: str,
           optional: bool = False) -> Any:
    """``value`` if it is a ``kind`` (or None when ``optional``), else a ConfigError of ``field``.

    The API's arguments are checked with it, so that a wrong one is said in the library's
    words (``task: expected a Task (getup.load_task), got 'T1'``), not as an AttributeError
    deep inside.

    Parameters
    ----------
    value : Any
        The argument.
    kind : type or tuple of types
        What it must be (a bool is never an int or a float here).
    field : str
        The argument's name.
    what : str
        What is expected, for the message.
    optional : bool
        None is accepted.
    """
    if value is None and optional:
        return value
    plain_bool = isinstance(value, bool) and bool not in (kind if isinstance(kind, tuple)
                                                          else (kind,))
    if plain_bool or not isinstance(value, kind):
        raise ConfigError(f"expected {what}, got {value!r}", field=field)
    return value


def data_path(*parts: str) -> Path:
    """Path of a data file shipped inside the package (``getup/data/...``)."""
    return Path(str(resources.files("getup").joinpath("data", *parts)))


def shipped_or_path(name_or_path: str | Path, folder: str, what: str, field: str) -> Path:
    """A shipped data file ``getup/data/<folder>/<name>.toml`` by name, or a user's .toml path.

    Parameters
    ----------
    name_or_path : str or Path
        A shipped file's name (no suffix) or a path ending in ``.toml`` (returned unchecked).
    folder : str
        The data folder under ``getup/data``, e.g. ``"tasks"``.
    what : str
        What the file is, for the message (e.g. ``"unknown task"``).
    field : str
        The ``field`` of the ConfigError.

    Raises
    ------
    ConfigError
        Of ``field`` (the argument that named the file): an unknown name, said as ``what``
        ('unknown task'), with the shipped ones listed.
    """
    expect(name_or_path, (str, os.PathLike), field, "a name or a path to a .toml file")
    path = Path(name_or_path)
    if path.suffix == ".toml":
        return path
    known = sorted(p.stem for p in data_path(folder).glob("*.toml"))
    if str(name_or_path) not in known:
        raise ConfigError(f"{what} {str(name_or_path)!r} (known: {', '.join(known)}, "
                          f"or a path to a .toml file)", field=field)
    return data_path(folder, f"{name_or_path}.toml")


def as_dict(obj: Any) -> Any:
    """A JSON-friendly nested dict of a dataclass (tuples become lists)."""
    if dataclasses.is_dataclass(obj):
        return {file_key(f): as_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, tuple | list):
        return [as_dict(v) for v in obj]
    return obj
