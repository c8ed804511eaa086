"""`getup check` shares no code with the planner: its imports, read with ast, transitively.

The checker package may import the standard library, NumPy, Pinocchio, its own modules and
the run-folder reader; any getup module it reaches is held to the same rule (so the reader
may not pull in the planner either). Importing a submodule also runs its parent packages'
``__init__``, which are followed too.
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
CHECKER = "getup.check"
READERS = {"getup.io", "getup.io.runs", "getup.io.run_fields", "getup.io.names",
           "getup.io.outputs", "getup._version", "getup._lazy"}
"""What the checker may use besides itself: the run-folder reader and the checks of its
fields, the format's names, the destination check of the run-folder writer (standard
library only), and the packages that holding them runs (``getup`` and ``getup.io`` load
their public names lazily, through ``getup._lazy``, the standard library only)."""
THIRD_PARTY = {"numpy", "pinocchio"}
PLANNER = ("getup.model", "getup.ocp", "getup.solve", "getup.io.records", "getup.io.task")


def _source(module: str) -> Path | None:
    """The file of a getup module or package, or None if there is none."""
    base = SRC.joinpath(*module.split("."))
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return path
    return None


def _imports(module: str, path: Path) -> set[str]:
    """Absolute names of the modules ``path`` imports (relative imports resolved).

    ``from X import y`` counts X and, when X.y is a module of getup, X.y as well.
    """
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out: set[str] = set()
    tree = ast.parse(path.read_text(), str(path))
    for block in ast.walk(tree):  # imports for type checkers only never run
        if isinstance(block, ast.If) and ast.unparse(block.test) == "TYPE_CHECKING":
            block.body = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[:len(parts) - node.level + 1])
                name = f"{base}.{node.module}" if node.module else base
            else:
                name = node.module or ""
            if name == "__future__":
                continue
            out.add(name)
            for alias in node.names:
                if _source(f"{name}.{alias.name}"):
                    out.add(f"{name}.{alias.name}")
                elif name == "getup" and alias.name in _lazy_api():
                    out.add(_lazy_api()[alias.name])  # loaded on first use from this module
    return out


def _lazy_api() -> dict[str, str]:
    """getup's public names and the modules they are loaded from (``_API`` of its __init__)."""
    tree = ast.parse((SRC / "getup" / "__init__.py").read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign | ast.AnnAssign):
            target = node.targets[0] if isinstance(node, ast.Assign) else node.target
            if getattr(target, "id", None) == "_API":
                return ast.literal_eval(node.value)
    raise AssertionError("getup/__init__.py defines no _API")


def _parents(module: str) -> list[str]:
    parts = module.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def _allowed(name: str) -> bool:
    top = name.split(".")[0]
    if top in sys.stdlib_module_names or top in THIRD_PARTY:
        return True
    return name == CHECKER or name.startswith(CHECKER + ".") or name in READERS or \
        name == "getup"


def reached(start: str) -> tuple[set[str], list[str]]:
    """Every module ``start`` reaches through imports, and the forbidden ones (with a path)."""
    seen, bad, todo = set(), [], [(start, start)]
    while todo:
        module, chain = todo.pop()
        if module in seen:
            continue
        seen.add(module)
        if not _allowed(module):
            bad.append(chain)
            continue
        path = _source(module) if module.split(".")[0] == "getup" else None
        if path is None:
            continue
        for name in sorted(_imports(module, path)) + _parents(module):
            todo.append((name, f"{chain} -> {name}"))
    return seen, bad


def test_the_checker_imports_nothing_of_the_planner():
    seen, bad = reached(CHECKER)
    assert not bad, "getup.check reaches forbidden modules:\n" + "\n".join(bad)
    assert {"getup.check.body", "getup.io.runs", "getup", "pinocchio", "numpy"} <= seen
    assert not [m for m in seen if m.startswith(PLANNER)]


@pytest.mark.parametrize("line", ["from getup.model.contact import normal_force",
                                  "from ..model.kinematics import joint_positions",
                                  "import casadi as ca",
                                  "from getup.model import dynamics",
                                  "from getup import solve_task"])
def test_the_rule_catches_a_forbidden_import(tmp_path, monkeypatch, line):
    """The same walk over a copy of the package with one more import line fails."""
    copy = tmp_path / "src"
    (copy / "getup" / "check").mkdir(parents=True)
    for path in (SRC / "getup" / "check").glob("*.py"):
        (copy / "getup" / "check" / path.name).write_text(path.read_text())
    for name in ("__init__.py", "_version.py", "io/__init__.py", "io/runs.py", "io/names.py",
                 "io/outputs.py",
                 "model/__init__.py", "model/contact.py", "model/kinematics.py",
                 "model/dynamics.py"):
        (copy / "getup" / name).parent.mkdir(parents=True, exist_ok=True)
        (copy / "getup" / name).write_text((SRC / "getup" / name).read_text())
    rows = copy / "getup" / "check" / "rows.py"
    rows.write_text(rows.read_text().replace("import numpy as np\n",
                                             f"import numpy as np\n{line}\n", 1))
    monkeypatch.setattr(sys.modules[__name__], "SRC", copy)
    _, bad = reached(CHECKER)
    assert bad and all("getup.check.rows" in chain for chain in bad)
