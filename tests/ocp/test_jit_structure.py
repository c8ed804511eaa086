"""JIT by structure: the numbers of a stage are an input of its library, so another N, T,
weight set, contact law or body compiles nothing, and the evaluations stay bitwise."""

import casadi as ca
import numpy as np
import pytest

from getup.io.task import load_task
from getup.model.params import load_contact, load_model
from getup.ocp import jit, lift
from getup.ocp.problem import Problem
from getup.ocp.stage import Formulation, static_torques

needs_cc = pytest.mark.skipif(jit.find_compiler() is None,
                              reason="no C compiler (cc or gcc) on PATH")
MODEL = load_model()
NOMINAL = load_contact("nominal")


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    """One cache directory for the module, so that each structure compiles once."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GETUP_CACHE_DIR", str(tmp_path_factory.mktemp("jit-cache")))
        yield


def form(task, N, law=NOMINAL, forces="E", dynamic=False):
    F = tuple(task.active_contacts)
    u0 = tuple(static_torques(MODEL, NOMINAL, F, np.asarray(task.q_start)))
    return Formulation(forces, F, dynamic, N, law, u0)


def nlp_values(P: Problem, seed: int = 3) -> list[np.ndarray]:
    """g, grad f, Jacobian and Hessian nonzeros at two random points."""
    s = ca.nlpsol("s", "ipopt", P.nlp, {"expand": False, **P.functions})
    rng, p, out = np.random.default_rng(seed), ca.DM(0, 1), []
    for _ in range(2):
        x = rng.uniform(-1, 1, P.n_variables)
        lam = rng.uniform(-2, 2, P.n_constraints)
        out += [np.array(s.get_function("nlp_g")(x, p)).ravel(),
                np.array(s.get_function("nlp_grad_f")(x, p)[1]).ravel(),
                np.array(s.get_function("nlp_jac_g")(x, p)[1].nonzeros()),
                np.array(s.get_function("nlp_hess_l")(x, p, 0.7, lam).nonzeros())]
    return out


@needs_cc
@pytest.mark.parametrize("forces, dynamic", [("E", False), ("A", True)])
def test_lifted_library_evaluates_the_baked_stage_to_the_bit(cache, forces, dynamic):
    task = load_task("T2")
    f = form(task, 7, forces=forces, dynamic=dynamic)
    ref = nlp_values(Problem(MODEL, task, f))          # SX virtual machine, numbers baked
    for _ in range(2):                                 # built, then from the recipe file
        new = nlp_values(Problem(MODEL, task, f, jit=True))
        for a, b in zip(ref, new):
            assert np.array_equal(a, b)


@needs_cc
def test_another_grid_horizon_law_weight_or_body_compiles_nothing(cache):
    task = load_task("T3")
    before = {p.name for p in jit.cache_entries()}
    Problem(MODEL, task, form(task, 30), jit=True)
    libraries = {p.name for p in jit.cache_entries()}
    assert len(libraries - before) <= 3  # stage with its reverse derivative, Jacobian, Hessian
    heavier = MODEL.__class__(**{**MODEL.__dict__, "m": tuple(1.05 * m for m in MODEL.m)})
    variants = [(MODEL, load_task("T3", [f"N={N}"]), N, NOMINAL) for N in (31, 40, 64, 100, 200)]
    variants += [(MODEL, load_task("T3", ["T=5.5"]), 100, NOMINAL),
                 (MODEL, load_task("T3", ["weights.qd=0.15"]), 30, NOMINAL),
                 (MODEL, task, 30, load_contact("relaxed")), (heavier, task, 30, NOMINAL)]
    for model, t, N, law in variants:
        Problem(model, t, form(t, N, law), jit=True)
        assert {p.name for p in jit.cache_entries()} == libraries, (N, t.T, law)


@needs_cc
def test_a_stage_seen_before_generates_no_code(cache, monkeypatch):
    task = load_task("T4")
    Problem(MODEL, task, form(task, 12), jit=True)

    def no_codegen(*args, **kwargs):
        raise AssertionError("code generated for a stage whose recipe is cached")

    monkeypatch.setattr(jit, "lift_numbers", no_codegen)
    P = Problem(MODEL, task, form(task, 12), jit=True)
    assert P.n_variables > 0


def test_lifted_source_has_no_numbers_and_counts_each_use():
    x = ca.SX.sym("x", 2)
    fun = ca.Function("f", [x], [ca.vertcat(0.3 * x[0] + 0.3 * x[1], x[0] * 2.5e-3)])
    source, numbers = lift.lift_numbers(fun)
    assert sorted(numbers) == sorted([0.3, 0.3, 2.5e-3])  # one entry a use
    body = source[source.index("static int casadi_f0"):]
    assert "0.3" not in body and "2.5" not in body
    # equal constants shared by CasADi or not: the same source
    y = ca.SX.sym("x", 2)
    other = ca.Function("f", [y], [ca.vertcat(0.7 * y[0] + 0.6 * y[1], y[0] * 9.0e-3)])
    assert lift.lift_numbers(other)[0] == source


def test_cached_mode_compiles_nothing_and_evaluates_the_same(tmp_path, monkeypatch):
    monkeypatch.setenv("GETUP_CACHE_DIR", str(tmp_path))
    task = load_task("T2")
    f = form(task, 6)
    P = Problem(MODEL, task, f, jit="cached")
    assert P.compiled == {"packed": False, "jac": False, "hess": False}
    assert jit.cache_entries() == []
    for a, b in zip(nlp_values(Problem(MODEL, task, f)), nlp_values(P)):
        assert np.array_equal(a, b)
