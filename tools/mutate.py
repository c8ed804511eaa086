"""``make mutate``: do the fast suite and ``getup check`` catch one-line physics mutations?

    python tools/mutate.py [--list tools/mutations.toml] [--only NAME ...] [--keep]
                           [--no-control] [--json FILE]

For each mutation of the list (TOML, see tools/mutations.toml): copy the repository's
tracked files to a temporary folder, apply the mutation (it fails loudly unless the old
text occurs exactly once), run the fast suite on the copy (``python -m pytest -q -x`` with
``PYTHONPATH=<copy>/src`` ahead of the editable install; the installed package is never
touched), make a small ``getup solve`` with the mutated code, and judge that run with
``getup check`` of the UNMUTATED tree (this repository's code: check is what a user runs
on a run from somewhere else). A control row runs the unmutated copy the same way first
(the suite and every solve must pass there, or the table means nothing).

Exit status 0 when every mutation is caught by the suite and, where its solve succeeds,
by the check; 1 otherwise.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib
from dataclasses import asdict, dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
FIRST = ("model/test_contact.py", "model/test_dynamics.py", "model/test_foot.py",
         "ocp/test_transcription.py", "check/test_physics.py",
         "check/test_independent.py", "model/test_params.py", "ocp/test_problem.py",
         "solve/test_ipopt.py", "solve/test_runner.py", "check/test_check.py")
"""Test files run first (fast, physics first), so that ``-x`` stops early; the rest follow."""


@dataclass
class Mutation:
    """One entry of the list: where, what, and which physics it breaks."""

    name: str
    file: str
    old: str
    new: str
    breaks: str
    solve: list[str]


@dataclass
class Outcome:
    """What happened to one mutation (or the control, ``name == "(none)"``)."""

    name: str
    suite_failed: bool | None = None
    first_failure: str = ""
    solved: bool | None = None
    solve_status: str = ""
    check_failed: bool | None = None
    check_rows: list[str] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def caught(self) -> bool:
        """Caught by the suite and, when the solve succeeded, by the check."""
        return bool(self.suite_failed) and (not self.solved or bool(self.check_failed))


def load(path: Path) -> list[Mutation]:
    """The mutations of a TOML list (see tools/mutations.toml)."""
    data = tomllib.loads(path.read_text())
    default = data.get("solve", ["T4", "--N", "40"])
    out = []
    for item in data["mutation"]:
        missing = [k for k in ("name", "file", "old", "new", "breaks") if k not in item]
        if missing:
            raise SystemExit(f"{path}: mutation {item.get('name', '?')!r} lacks {missing}")
        out.append(Mutation(solve=list(item.get("solve", default)),
                            **{k: item[k] for k in ("name", "file", "old", "new", "breaks")}))
    return out


def copy_tree(dest: Path) -> None:
    """The repository's tracked files (as they are in the work tree) into ``dest``."""
    files = subprocess.run(["git", "ls-files", "-z"], cwd=REPO, check=True,
                           capture_output=True).stdout.decode().split("\0")
    for name in filter(None, files):
        src = REPO / name
        if src.is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)


def apply(tree: Path, m: Mutation) -> None:
    """Replace ``m.old`` by ``m.new`` in ``tree / m.file``; exactly one occurrence, or exit."""
    path = tree / m.file
    if not path.is_file():
        raise SystemExit(f"mutation {m.name!r}: no file {m.file}")
    text = path.read_text()
    count = text.count(m.old)
    if count != 1:
        raise SystemExit(f"mutation {m.name!r}: the old text occurs {count} times in {m.file} "
                         f"(expected exactly once): {m.old!r}")
    path.write_text(text.replace(m.old, m.new))


def env_for(tree: Path | None, cache: Path) -> dict[str, str]:
    """The environment of a child: the copy's src first on the path (or nothing added)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(OMP_NUM_THREADS="1", MPLBACKEND="Agg", GETUP_CACHE_DIR=str(cache))
    if tree is not None:
        env["PYTHONPATH"] = str(tree / "src")
    return env


def run(cmd: list[str], cwd: Path, env: dict[str, str], timeout: float) -> tuple[int, str]:
    """Return code and combined output of ``cmd`` (124 on a timeout)."""
    try:
        p = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True,
                           timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        return 124, f"timeout after {timeout:g} s\n{exc.stdout or ''}"
    return p.returncode, p.stdout + p.stderr


def failed_rows(text: str) -> list[str]:
    """``name worst`` of each FAIL line of a check's output."""
    rows = []
    for line in text.splitlines():
        hit = re.match(r"\s*FAIL (.+?)\s+worst\s+(\S+) (\S+(?: m)?)", line)
        if hit:
            rows.append(f"{hit.group(1).strip()} {hit.group(2)} {hit.group(3)}")
    return rows


def one(name: str, tree: Path, solve: list[str], cache: Path, suite: bool) -> Outcome:
    """Suite, solve and check of the (mutated) copy ``tree``."""
    t0 = time.perf_counter()
    out = Outcome(name)
    env = env_for(tree, cache)
    code, text = run([sys.executable, "-c", "import getup; print(getup.__file__)"], tree, env, 60)
    if code or not text.strip().startswith(str(tree)):
        raise SystemExit(f"{name}: the copy's getup is not the one imported: {text.strip()}")
    if suite:
        tests = [f"tests/{f}" for f in FIRST if (tree / "tests" / f).is_file()]
        tests += sorted(p.relative_to(tree / "tests").as_posix()
                        for p in (tree / "tests").rglob("test_*.py")
                        if p.relative_to(tree / "tests").as_posix() not in FIRST)
        tests = [t if t.startswith("tests/") else f"tests/{t}" for t in tests]
        code, text = run([sys.executable, "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider",
                          *tests], tree, env, 1800)
        out.suite_failed = code != 0
        hit = re.search(r"^(?:FAILED|ERROR) (\S+)", text, re.M)
        out.first_failure = hit.group(1) if hit else ("" if code == 0 else f"exit {code}")
    folder = tree / "mutated-run"
    code, text = run([sys.executable, "-m", "getup", "solve", *solve, "--out", str(folder),
                      "--force", "--quiet"], tree, env, 900)
    out.solved = code == 0
    out.solve_status = f"exit {code}"
    if (folder / "summary.json").is_file():
        stages = json.loads((folder / "summary.json").read_text()).get("stages") or [{}]
        out.solve_status = str(stages[-1].get("status", out.solve_status))
        code, text = run([sys.executable, "-m", "getup", "check", str(folder)], REPO,
                         env_for(None, cache), 300)
        out.check_failed = code != 0
        out.check_rows = failed_rows(text) or ([] if code in (0, 1) else [text.strip()[-200:]])
    out.seconds = time.perf_counter() - t0
    return out


def _mark(value: bool | None, yes: str = "yes", no: str = "no") -> str:
    return "-" if value is None else (yes if value else no)


def table(outcomes: list[Outcome]) -> str:
    """The results as a Markdown table."""
    lines = ["| mutation | suite fails? (first failure) | solve succeeded? | check fails? "
             "(rows) | caught | s |",
             "|---|---|---|---|---|---|"]
    for o in outcomes:
        suite = f"{_mark(o.suite_failed)} {o.first_failure}".strip()
        solve = f"{_mark(o.solved)} ({o.solve_status})"
        check = f"{_mark(o.check_failed)} {'; '.join(o.check_rows)}".strip()
        caught = "control" if o.name == "(none)" else ("yes" if o.caught else "**NO**")
        lines.append(f"| {o.name} | {suite} | {solve} | {check} | {caught} | "
                     f"{o.seconds:.0f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the list; print the table; 0 when every mutation is caught."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--list", type=Path, default=REPO / "tools" / "mutations.toml")
    ap.add_argument("--only", nargs="*", help="names of the mutations to run")
    ap.add_argument("--keep", action="store_true", help="keep the temporary copies")
    ap.add_argument("--no-control", action="store_true", help="skip the unmutated control")
    ap.add_argument("--json", type=Path, help="also write the outcomes to this file")
    ap.add_argument("--cache", type=Path,
                    default=Path(tempfile.gettempdir()) / "getup-mutate-jit",
                    help="JIT cache of the children (not the user's)")
    args = ap.parse_args(argv)
    mutations = load(args.list)
    if args.only:
        unknown = set(args.only) - {m.name for m in mutations}
        if unknown:
            raise SystemExit(f"unknown mutations: {sorted(unknown)}")
        mutations = [m for m in mutations if m.name in args.only]
    args.cache.mkdir(parents=True, exist_ok=True)
    root = Path(tempfile.mkdtemp(prefix="getup-mutate-"))
    outcomes, t0 = [], time.perf_counter()
    try:
        for m in mutations:  # every mutation applies to a fresh copy, before anything runs
            probe = root / "probe"
            copy_tree(probe)
            apply(probe, m)
            shutil.rmtree(probe)
        if not args.no_control:
            tree = root / "control"
            copy_tree(tree)
            solves = sorted({tuple(m.solve) for m in mutations})
            o = one("(none)", tree, list(solves[0]), args.cache, suite=True)
            for extra in solves[1:]:
                o2 = one("(none)", tree, list(extra), args.cache, suite=False)
                o.solved = o.solved and o2.solved
                o.check_failed = bool(o.check_failed or o2.check_failed)
                o.check_rows += o2.check_rows
                o.seconds += o2.seconds
            outcomes.append(o)
            print(table(outcomes[-1:]).splitlines()[-1], flush=True)
            if o.suite_failed or not o.solved or o.check_failed:
                print("the unmutated copy does not pass: fix that first", file=sys.stderr)
                return 1
        for i, m in enumerate(mutations):
            tree = root / f"m{i:02d}"
            copy_tree(tree)
            apply(tree, m)
            outcomes.append(one(m.name, tree, m.solve, args.cache, suite=True))
            print(table(outcomes[-1:]).splitlines()[-1], flush=True)
            if not args.keep:
                shutil.rmtree(tree, ignore_errors=True)
    finally:
        if not args.keep:
            shutil.rmtree(root, ignore_errors=True)
    print(f"\n{table(outcomes)}\n\nmake mutate: {time.perf_counter() - t0:.0f} s, "
          f"{len(mutations)} mutations" + (f", copies kept in {root}" if args.keep else ""))
    if args.json:
        args.json.write_text(json.dumps([asdict(o) | {"caught": o.caught} for o in outcomes],
                                        indent=2))
    missed = [o.name for o in outcomes if o.name != "(none)" and not o.caught]
    print("every mutation caught" if not missed else f"NOT caught: {', '.join(missed)}")
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
