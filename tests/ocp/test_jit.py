"""JIT compilation of the stage functions: same values and derivatives, on-disk cache."""

import threading

import casadi as ca
import numpy as np
import pytest

from getup.io.records import ConfigError
from getup.io.task import load_task
from getup.model.params import load_contact, load_model
from getup.ocp import jit
from getup.ocp.problem import Problem
from getup.ocp.stage import Formulation, static_torques
from getup.solve.plan import load_plan

needs_cc = pytest.mark.skipif(jit.find_compiler() is None,
                              reason="no C compiler (cc or gcc) on PATH")
MODEL = load_model()
NOMINAL = load_contact("nominal")
RTOL = 1e-12


@pytest.fixture(scope="module")
def module_cache(tmp_path_factory):
    """One cache directory for the module, so the stage functions compile once."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GETUP_CACHE_DIR", str(tmp_path_factory.mktemp("jit-cache")))
        yield


@pytest.fixture(scope="module")
def problems(module_cache):
    """The same small scheme-A problem (F+C, dynamic, N = 6) without and with JIT."""
    t = load_task("T1")
    active_contacts = (1, 4, 5)
    u0 = tuple(static_torques(MODEL, NOMINAL, active_contacts, np.asarray(t.q_start)))
    form = Formulation("A", active_contacts, True, 6, NOMINAL, u0)
    return Problem(MODEL, t, form), Problem(MODEL, t, form, jit=True)


def tiny() -> ca.Function:
    x = ca.SX.sym("x", 3)
    return ca.Function("tiny", [x], [ca.sin(x) * x[0], ca.sumsqr(x)])


def close(a, b) -> None:
    a, b = np.array(ca.densify(ca.DM(a))), np.array(ca.densify(ca.DM(b)))
    assert a.shape == b.shape
    np.testing.assert_allclose(a, b, rtol=RTOL, atol=RTOL * max(1.0, np.abs(b).max()))


@needs_cc
def test_compiled_stage_functions_equal_sx(problems):
    P, Pj = problems
    rng = np.random.default_rng(1)
    a, aj = P.assembly, Pj.assembly
    for _ in range(3):
        Z = rng.uniform(-1, 1, (a.nz, a.N))
        lam = rng.uniform(-2, 2, (a.nc, a.N))
        sigma = rng.uniform(0, 1, (1, a.N))
        close(aj.jac_stage(Z), a.jac_stage(Z))
        close(aj.hess_stage(Z, sigma, lam), a.hess_stage(Z, sigma, lam))
    fg = [ca.Function("fg", [p.nlp["x"]], [p.nlp["f"], p.nlp["g"]]) for p in problems]
    x0 = rng.uniform(-1, 1, P.n_variables)
    for v, vj in zip(fg[0](x0), fg[1](x0)):
        close(vj, v)


@needs_cc
def test_jit_problem_derivatives_equal_non_jit(problems):
    solvers = [ca.nlpsol("s", "ipopt", p.nlp, {"expand": False, **p.functions})
               for p in problems]
    P = problems[0]
    rng = np.random.default_rng(2)
    p = ca.DM(0, 1)
    for _ in range(2):
        x0 = rng.uniform(-1, 1, P.n_variables)
        lam_f, lam_g = rng.uniform(0, 1), rng.uniform(-2, 2, P.n_constraints)
        args = {"nlp_grad_f": (x0, p), "nlp_jac_g": (x0, p),
                "nlp_hess_l": (x0, p, lam_f, lam_g)}
        for name, arg in args.items():
            ref, new = (s.get_function(name)(*arg) for s in solvers)
            ref, new = (v if isinstance(v, tuple | list) else [v] for v in (ref, new))
            for r, n in zip(ref, new):
                assert r.sparsity() == n.sparsity(), name
                close(n, r)


@needs_cc
def test_cache_is_reused(tmp_path, monkeypatch):
    monkeypatch.setenv("GETUP_CACHE_DIR", str(tmp_path / "cache"))
    calls = []
    run = jit.subprocess.run

    def counting_run(*args, **kwargs):
        calls.append(args)
        return run(*args, **kwargs)

    monkeypatch.setattr(jit.subprocess, "run", counting_run)
    f = jit.compiled(tiny())
    (so,) = (tmp_path / "cache").iterdir()
    inode = so.stat().st_ino
    g = jit.compiled(tiny())
    assert len(calls) == 1
    assert so.stat().st_ino == inode  # the same file, not rebuilt
    x = [0.3, -1.2, 2.0]
    for a, b, ref in zip(f(x), g(x), tiny()(x)):
        close(a, ref)
        close(b, ref)
    jit.compiled(tiny(), reverse=True)
    assert len(calls) == 2
    assert len(list((tmp_path / "cache").iterdir())) == 2
    jit.compiled(tiny(), flags=("-O0",))  # other flags: another library, not a cache hit
    assert len(calls) == 3
    assert len(list((tmp_path / "cache").iterdir())) == 3


@needs_cc
def test_reverse_derivative_is_compiled_along(tmp_path, monkeypatch):
    monkeypatch.setenv("GETUP_CACHE_DIR", str(tmp_path))
    x = ca.MX.sym("x", 3)
    grads = [ca.Function("g", [x], [ca.gradient(ca.sum2(f.map(4)(ca.repmat(x, 1, 4))[1]), x)])
             for f in (tiny(), jit.compiled(tiny(), reverse=True))]
    close(grads[1]([0.3, -1.2, 2.0]), grads[0]([0.3, -1.2, 2.0]))
    with pytest.raises(RuntimeError, match=r"[Dd]erivative"):
        ca.gradient(jit.compiled(tiny())(x)[1], x)


@needs_cc
def test_concurrent_compiles_leave_one_complete_library(tmp_path, monkeypatch):
    monkeypatch.setenv("GETUP_CACHE_DIR", str(tmp_path))
    errors = []

    def work():
        try:
            jit.compiled(tiny())
        except RuntimeError as exc:
            errors.append(exc)

    threads = [threading.Thread(target=work) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors
    assert [p.suffix for p in tmp_path.iterdir()] == [".so"]


@needs_cc
def test_compile_failure_raises(tmp_path, monkeypatch):
    monkeypatch.setenv("GETUP_CACHE_DIR", str(tmp_path))
    with pytest.raises(RuntimeError, match="failed with exit code"):
        jit.compiled(tiny(), flags=("-fno-such-flag-getup",))
    assert list(tmp_path.iterdir()) == []


def test_no_compiler_raises(tmp_path, monkeypatch):
    monkeypatch.setenv("GETUP_CACHE_DIR", str(tmp_path))
    monkeypatch.setenv("PATH", str(tmp_path))
    with pytest.raises(RuntimeError, match="no C compiler"):
        jit.compiled(tiny())


def test_stage_plan_jit_option(tmp_path):
    path = tmp_path / "plan.toml"
    stage = '[[stages]]\nname = "s"\nmodel = "static"\n'
    path.write_text(f'name = "p"\ndescription = "d"\n{stage}jit = true\n{stage}')
    assert [s.jit for s in load_plan(path).stages] == [True, False]
    path.write_text(f'name = "p"\ndescription = "d"\n{stage}jit = "yes"\n')
    with pytest.raises(ConfigError, match="jit"):
        load_plan(path)


@needs_cc
def test_jit_solve_takes_the_same_iterations(problems):
    from getup.solve.ipopt import SolverSettings, solve

    results = []
    for p in problems:
        bounds = {"lbx": p.lbx, "ubx": p.ubx, "lbg": p.lbg, "ubg": p.ubg}
        results.append(solve(p.nlp, bounds, np.zeros(p.n_variables),
                             SolverSettings(max_iter=40), functions=p.functions))
    ref, new = results
    assert new.iterations == ref.iterations
    assert new.status == ref.status
    # Same iterates up to rounding (a compiler may contract a*b+c into one FMA).
    np.testing.assert_allclose(new.x, ref.x, rtol=1e-8, atol=1e-10)


@needs_cc
def test_a_cache_hit_marks_the_library_used(tmp_path, monkeypatch):
    import os

    monkeypatch.setenv("GETUP_CACHE_DIR", str(tmp_path))
    jit.compiled(tiny())
    (lib,) = jit.cache_entries()
    os.utime(lib, (0.0, 0.0))
    jit.compiled(tiny())  # a cache hit: age now counts from this use
    assert lib.stat().st_mtime > 1e9
