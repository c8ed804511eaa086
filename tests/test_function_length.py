"""Functions a reader can hold in mind: none in solve/, sim/, sweep/ or cli/ over MAX_LINES.

Every function and method (nested ones too) of those rooms is read with :mod:`ast`; its
length is its lines from ``def`` to its last line, docstring included.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "getup"

ROOMS = ("solve", "sim", "sweep", "cli")
"""The rooms held to the limit (sim's subpackage mujoco/ with them)."""

MAX_LINES = 90
"""Longest function allowed, lines (the style's "under about 80", with some slack)."""

KNOWN: dict[str, str] = {}
"""Functions over the limit still, each with what takes it under; a function listed here that
is no longer over the limit fails :func:`test_no_stale_exception`, so the list only shrinks."""


def long_functions(source: str, limit: int = MAX_LINES) -> dict[str, int]:
    """The functions of ``source`` longer than ``limit`` lines: {qualified name: lines}."""
    out: dict[str, int] = {}

    def visit(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                name = f"{prefix}{child.name}"
                if not isinstance(child, ast.ClassDef):
                    lines = child.end_lineno - child.lineno + 1
                    if lines > limit:
                        out[name] = lines
                visit(child, f"{name}.")
            else:
                visit(child, prefix)

    visit(ast.parse(source), "")
    return out


def _rooms_long(limit: int = MAX_LINES) -> dict[str, int]:
    found = {}
    for room in ROOMS:
        for path in sorted((PACKAGE / room).rglob("*.py")):
            rel = path.relative_to(PACKAGE).as_posix()
            for name, lines in long_functions(path.read_text(), limit).items():
                found[f"{rel}:{name}"] = lines
    return found


def test_no_function_over_the_limit():
    over = {k: v for k, v in _rooms_long().items() if k not in KNOWN}
    assert not over, "functions over {} lines: {}".format(
        MAX_LINES, ", ".join(f"{k} ({v})" for k, v in sorted(over.items())))


def test_no_stale_exception():
    found = _rooms_long()
    stale = sorted(k for k in KNOWN if k not in found)
    assert not stale, f"no longer over {MAX_LINES} lines, drop them from KNOWN: {stale}"


LONG = "def outer():\n" + "    x = 1\n" * 95 + "\n\nclass C:\n    def short(self):\n        " \
       "return 1\n\n    def long(self):\n" + "        y = 2\n" * 91 + "        return y\n"


@pytest.mark.parametrize(("limit", "expected"), [
    (MAX_LINES, {"outer": 96, "C.long": 93}),
    (93, {"outer": 96}),
    (200, {}),
])
def test_the_rule_sees_a_long_function(limit, expected):
    assert long_functions(LONG, limit) == expected


def test_the_rule_sees_a_nested_function():
    inner = "def f():\n    def g():\n" + "        pass\n" * 100 + "    return g\n"
    assert long_functions(inner) == {"f": 103, "f.g": 101}
