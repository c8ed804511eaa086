"""The numbers of a generated C function lifted into an input: C source by structure only.

CasADi folds every number of an SX graph (a stage's interval length, weights, contact law
and body, and the products of them that differentiation creates) into constants, and its
C code generator writes each one as an assignment ``aK=<number>;`` to a work variable.
:func:`lift_numbers` rewrites the generated body so that each *use* of such a constant
reads its own entry ``cn[j]`` of one extra input ``cn = arg[n]`` (j counting the uses in
order), and renames the work variables canonically (each value gets the lowest work variable free at
its assignment). The operations, their order and their operands are untouched, so the lifted
function evaluates the same floating-point operations as the original (same results to the
bit), and its text no longer depends on the values: neither on the numbers themselves nor
on which of them happen to be equal (CasADi shares one node between equal constants, which
changes the work-variable allocation of the generated code). Two graphs of one structure
evaluated at other values (another grid, horizon, weight set, law or body) give the same
lifted source, hence one library (:mod:`getup.ocp.jit`).
"""

from __future__ import annotations

import heapq
import re

import casadi as ca
import numpy as np

SENTINEL = 7919
"""Placeholder size of the numbers input while the code is generated, replaced by the count
of uses once it is known (a prime that no other size of a stage has)."""

_BODY = re.compile(r"(static int casadi_f\d+\(const casadi_real\*\* arg, casadi_real\*\* res, "
                   r"casadi_int\* iw, casadi_real\* w, int mem\) \{\n)(.*?)(\n  return 0;\n\})",
                   re.S)
_DECL = re.compile(r"^  casadi_real a\d+(, a\d+)*;$")
_CONST = re.compile(r"^  (a\d+)=(-?(?:\d+\.\d*(?:e[+-]?\d+)?|casadi_inf|NAN|nan));$")
_ASSIGN = re.compile(r"^  (a\d+)=(.*);$")
_OUTPUT = re.compile(r"^  (if \(res\[\d+\]!=0\) res\[\d+\]\[\d+\]=)(a\d+);$")
_VAR = re.compile(r"\ba\d+\b")


def c_source(fun: ca.Function, reverse: bool = False) -> str:
    """Self-contained C source of ``fun`` (no header), exporting the symbol ``fun.name()``.

    Parameters
    ----------
    fun : casadi.Function
    reverse : bool
        Also export ``fun.reverse(1)`` as ``adj1_<name>``, the symbol that
        :func:`casadi.external` looks up for a reverse-mode derivative.

    Returns
    -------
    str
        The C source.
    """
    gen = ca.CodeGenerator(f"{fun.name()}.c", {"with_header": False})
    gen.add(fun)
    if reverse:
        gen.add(fun.reverse(1))
    return gen.dump()


class LiftError(RuntimeError):
    """The generated code has a line :func:`lift_numbers` does not know."""


def _number(text: str) -> float:
    if text.lstrip("-") == "casadi_inf":
        return -np.inf if text.startswith("-") else np.inf
    return float(text)


def _lift_body(body: str, index: int, values: list[float]) -> str:
    """One function body rewritten (see module docstring); appends the numbers to ``values``."""
    consts: dict[str, float] = {}
    names: dict[str, int] = {}
    lines: list[tuple[int | None, str, list[int]]] = []  # (target temp, text, temps read)

    for line in body.split("\n"):
        if not line.strip() or _DECL.match(line):
            continue
        m = _CONST.match(line)
        if m:
            consts[m.group(1)] = (_number(m.group(2)), m.group(2))
            names.pop(m.group(1), None)
            continue
        m = _OUTPUT.match(line) or _ASSIGN.match(line)
        if not m:
            raise LiftError(f"jit: unknown line in generated code: {line.strip()!r}")
        reads: list[int] = []

        def operand(match: re.Match, reads: list[int] = reads) -> str:
            var = match.group(0)
            if var in consts:
                values.append(consts[var][0])
                return f"cn[{len(values) - 1}]"
            if var not in names:
                raise LiftError(f"jit: {var} is read before it is written")
            reads.append(names[var])
            return f"@{names[var]}@"

        if m.re is _OUTPUT:
            lines.append((None, f"  {m.group(1)}{_VAR.sub(operand, m.group(2))};", reads))
            continue
        rhs = _VAR.sub(operand, m.group(2))
        consts.pop(m.group(1), None)
        names[m.group(1)] = len(lines)
        lines.append((len(lines), rhs, reads))
    return f"  const casadi_real* cn=arg[{index}];\n" + _allocate(lines)


def _allocate(lines: list[tuple[int | None, str, list[int]]]) -> str:
    """Assign the single-assignment temporaries to work variables ``aK`` (a free variable is
    reused, lowest K first), and write the body with their declarations."""
    last: dict[int, int] = {}
    for pos, (_, _, reads) in enumerate(lines):
        for r in reads:
            last[r] = pos
    free: list[int] = []
    slot: dict[int, int] = {}
    out: list[str] = []
    n_slots = 0
    for pos, (target, text, reads) in enumerate(lines):
        text = re.sub(r"@(\d+)@", lambda m: f"a{slot[int(m.group(1))]}", text)
        for r in set(reads):
            if last[r] == pos:
                heapq.heappush(free, slot[r])
        if target is None:
            out.append(text)
            continue
        if free:
            k = heapq.heappop(free)
        else:
            k, n_slots = n_slots, n_slots + 1
        slot[target] = k
        out.append(f"  a{k}={text};")
        if target not in last:  # never read
            heapq.heappush(free, k)
    decl = [f"  casadi_real {', '.join(f'a{k}' for k in range(i, min(i + 12, n_slots)))};"
            for i in range(0, n_slots, 12)]
    return "\n".join(decl + out)


def lift_numbers(fun: ca.Function, reverse: bool = False) -> tuple[str, np.ndarray]:
    """C source of ``fun`` with one extra last input, ``numbers``, holding its constants.

    Parameters
    ----------
    fun : casadi.Function
        An SX Function.
    reverse : bool
        Also export its reverse derivative as ``adj1_<name>`` (the symbol
        :func:`casadi.external` looks up), with ``numbers`` where the reverse derivative of
        the lifted function has it (after the inputs of ``fun``); its constants follow
        those of ``fun`` in the same input.

    Returns
    -------
    source : str
        The C source (no header). The library built from it exports ``fun.name()`` with the
        inputs of ``fun`` and then ``numbers`` (K,), and the outputs of ``fun``.
    numbers : ndarray (K,)
        The values of ``numbers``.

    Raises
    ------
    LiftError
        If the generated code holds a line of a form not known here.
    """
    ins = [ca.SX.sym(f"i{i}", fun.sparsity_in(i)) for i in range(fun.n_in())]
    extra = ca.SX.sym("numbers", SENTINEL)
    lifted = ca.Function(fun.name(), [*ins, extra], fun.call(ins),
                         [*fun.name_in(), "numbers"], fun.name_out())
    raw = c_source(lifted, reverse)
    if re.search(rf"\b{SENTINEL}\.", raw):
        raise LiftError(f"jit: {fun.name()} holds the number {SENTINEL} itself")
    values: list[float] = []
    index = fun.n_in()
    pieces, last = [], 0
    for m in _BODY.finditer(raw):
        pieces += [raw[last:m.start(2)], _lift_body(m.group(2), index, values)]
        last = m.end(2)
    source = "".join([*pieces, raw[last:]])
    if len(values) == 0:
        values.append(0.0)  # a dense input of size zero is not one
    return re.sub(rf"\b{SENTINEL}\b(?!\.)", str(len(values)), source), np.array(values)
