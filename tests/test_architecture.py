"""The architecture, from the code's own imports: dependencies point one way, no cycles,
and the command line uses only the public API.

Every ``import`` and ``from ... import`` of every module under src/getup (at module level
and inside functions) is read with :mod:`ast`, and so is every string constant that names a
getup module (what ``importlib.import_module`` would load); nothing is imported or executed.
A package's ``__init__.py`` names its public names' modules as strings (:mod:`getup._lazy`):
those are loaded on first use, never while the package is imported, so they count for the
rooms' rules but not for import cycles.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = SRC / "getup"

ALLOWED = {
    "io": {"io"},
    "model": {"io", "model"},
    "ocp": {"io", "model", "ocp"},
    "solve": {"io", "model", "ocp", "solve"},
    "check": {"io", "check"},
    "viz": {"io", "model", "viz"},
    "sim": {"io", "model", "ocp", "sim"},
    "sweep": {"io", "model", "ocp", "solve", "check", "viz", "sim", "sweep"},
    "bench": {"io", "model", "ocp", "solve", "check", "viz", "sweep", "bench"},
    "cli": {"io", "model", "ocp", "solve", "check", "viz", "sim", "sweep", "bench", "cli"},
}
"""Which subpackages each subpackage may import (besides the leaf ``getup._version``).
Layers: io <- model <- ocp <- solve <- {sim, sweep, bench} <- cli; check and viz read run
folders (io) and viz draws with the model's kinematics; nothing below cli imports cli."""

LEAVES = {"getup._version", "getup.numerics", "getup._lazy", "getup.procs"}
"""Modules any module may import: they import nothing of getup but each other (``procs``
starts children under ``numerics``' pin)."""

CLI_API = {"getup", "getup._version", "getup.numerics",
           *(f"getup.{room}" for room in ALLOWED if room != "cli")}
"""What ``getup.cli`` may import besides its own modules: the package's public API and each
room's (its ``__init__``), and the pinned numerics."""

SOLVER_MODULE = "getup.solve.ipopt"
"""The one module that calls CasADi's ``nlpsol``."""


def _module_name(path: Path) -> str:
    parts = path.relative_to(SRC).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in PACKAGE.rglob("*.py")}


def _resolve(name: str) -> str:
    """The module ``name`` refers to: itself, or the module defining the imported symbol."""
    while name not in MODULES and "." in name:
        name = name.rsplit(".", 1)[0]
    return name


def _imports(module: str, lazy: bool = True) -> set[str]:
    """The getup modules ``module`` imports (absolute and relative, anywhere in the file);
    without ``lazy``, not the modules a package's ``__init__`` names as strings."""
    path = MODULES[module]
    tree = ast.parse(path.read_text(), filename=str(path))
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    by_name = lazy or path.name != "__init__.py"
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            names = [node.value] if by_name and "." in node.value and node.value in MODULES else []
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                base = f"{anchor}.{base}" if base else anchor
            names = [f"{base}.{a.name}" for a in node.names]
        else:
            continue
        out |= {_resolve(n) for n in names if n == "getup" or n.startswith("getup.")}
    return out - {module}


GRAPH = {m: _imports(m) for m in MODULES}
EAGER = {m: _imports(m, lazy=False) for m in MODULES}
"""The imports done while a module is imported (no package's lazy names)."""


def _subpackage(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] in ALLOWED else None


def test_every_module_belongs_to_a_room():
    loose = [m for m in MODULES
             if _subpackage(m) is None and m not in {"getup", "getup.__main__", *LEAVES}]
    assert not loose, f"modules outside the subpackages: {loose}"


def violations(graph: dict[str, set[str]], room: str) -> list[str]:
    """The imports of ``room``'s modules that :data:`ALLOWED` does not allow."""
    bad = []
    for module, targets in graph.items():
        if _subpackage(module) != room:
            continue
        for target in sorted(targets - LEAVES):
            if target == "getup" or _subpackage(target) not in ALLOWED[room]:
                bad.append(f"{module} imports {target}")
    return bad


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` as a list of modules (first = last), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> list[str] | None:
        state[m] = 1
        stack.append(m)
        for t in sorted(graph.get(m, ())):
            if state.get(t) == 1:
                return [*stack[stack.index(t):], t]
            if t not in state and (found := visit(t)):
                return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state and (found := visit(m)):
            return found
    return None


@pytest.mark.parametrize("room", sorted(ALLOWED))
def test_imports_point_one_way(room):
    bad = violations(GRAPH, room)
    assert not bad, "\n".join(bad)


def test_leaves_import_nothing_of_getup():
    assert all(GRAPH[m] <= LEAVES for m in LEAVES), {m: GRAPH[m] for m in LEAVES}


def test_no_import_cycle():
    cycle = find_cycle(EAGER)
    assert cycle is None, "import cycle: " + " -> ".join(cycle or [])


def cli_violations(graph: dict[str, set[str]]) -> list[str]:
    """The imports of ``getup.cli``'s modules beyond :data:`CLI_API` and ``getup.cli``."""
    return [f"{module} imports {target}" for module, targets in sorted(graph.items())
            if _subpackage(module) == "cli"
            for target in sorted(targets)
            if target not in CLI_API and _subpackage(target) != "cli"]


def test_the_command_line_uses_only_the_public_api():
    bad = cli_violations(GRAPH)
    assert not bad, "\n".join(bad)


def test_the_rules_see_a_wrong_import_and_a_cycle():
    fake = {**GRAPH, "getup.model.kinematics": GRAPH["getup.model.kinematics"]
            | {"getup.solve.ipopt"}}
    assert violations(fake, "model") == ["getup.model.kinematics imports getup.solve.ipopt"]
    assert violations({**GRAPH, "getup.viz.plots": {"getup.cli"}}, "viz") == [
        "getup.viz.plots imports getup.cli"]
    assert "getup.sim.setup" in GRAPH["getup.sweep.forkserver"]  # a string constant is one
    assert "getup.sim.setup" in GRAPH["getup.sim"] and "getup.sim.setup" not in EAGER["getup.sim"]
    deep = {**GRAPH, "getup.cli.simulate": GRAPH["getup.cli.simulate"] | {"getup.sim.plant"}}
    assert cli_violations(deep) == ["getup.cli.simulate imports getup.sim.plant"]
    assert "getup.viz" in GRAPH["getup.cli.simulate"]  # imported inside cmd_simulate
    assert violations({**GRAPH, "getup.sweep.run": {"getup.cli"}}, "sweep") == [
        "getup.sweep.run imports getup.cli"]
    looped = {"getup.io.task": {"getup.io.runs"}, "getup.io.runs": {"getup.io.task"}}
    assert find_cycle(looped) == ["getup.io.runs", "getup.io.task", "getup.io.runs"]


def _calls_nlpsol(module: str) -> bool:
    """``casadi.nlpsol`` used as an attribute, a name, or imported from casadi."""
    tree = ast.parse(MODULES[module].read_text())
    return any((isinstance(n, ast.Attribute) and n.attr == "nlpsol")
               or (isinstance(n, ast.Name) and n.id == "nlpsol")
               or (isinstance(n, ast.alias) and n.name == "nlpsol") for n in ast.walk(tree))


def test_only_one_module_calls_the_solver():
    callers = sorted(m for m in MODULES if _calls_nlpsol(m))
    assert callers == [SOLVER_MODULE]


def _runs_a_program(source: str) -> list[str]:
    """What in a module's ``source`` runs a program in this process: ``runpy``, or
    ``sys.argv`` rewritten."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import | ast.ImportFrom):
            names = [a.name for a in node.names] + [getattr(node, "module", None) or ""]
            if "runpy" in names:
                found.append("imports runpy")
        elif isinstance(node, ast.Assign | ast.AugAssign):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            found += ["rewrites sys.argv" for t in targets
                      if ast.unparse(t).startswith("sys.argv")]
    return found


def test_nothing_below_the_command_line_runs_it():
    """Sweeps and benches call the library on records, never the command line's argv."""
    bad = [f"{m} {what}" for m in sorted(MODULES) if _subpackage(m) not in (None, "cli")
           for what in _runs_a_program(MODULES[m].read_text())]
    assert not bad, "\n".join(bad)
    fake = "def f():\n    import runpy, sys\n    sys.argv = ['getup', 'simulate']\n"
    assert _runs_a_program(fake) == ["imports runpy", "rewrites sys.argv"]
