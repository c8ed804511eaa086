"""JIT compilation of the stage functions: same values and derivatives, on-disk cache."""


import casadi as ca
import numpy as np
import pytest

from getup.io.task import load_task
from getup.model.params import load_contact, load_model
from getup.ocp import jit
from getup.ocp.problem import Problem
from getup.ocp.stage import Formulation, static_torques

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


def _fake_library(folder, key_char: str, age_days: float):
    """A 1 kB file named like a cache entry, last used ``age_days`` ago."""
    import os
    import time

    path = folder / f"{key_char * 64}.so"
    path.write_bytes(b"\0" * 1000)
    stamp = time.time() - age_days * 86400.0
    os.utime(path, (stamp, stamp))
    return path


def test_cache_prune_by_age_and_clear_touch_only_getups_files(tmp_path, monkeypatch, capsys):
    from getup import cli

    monkeypatch.setenv("GETUP_CACHE_DIR", str(tmp_path))
    old, new = _fake_library(tmp_path, "a", 40.0), _fake_library(tmp_path, "b", 1.0)
    foreign = tmp_path / "notes.so"
    foreign.write_text("not ours")
    assert jit.cache_entries() == [old, new]  # oldest use first; the foreign file is ignored
    assert cli.main(["cache"]) == 0
    assert "2 compiled libraries, 2 kB" in capsys.readouterr().out
    assert cli.main(["cache", "--older-than", "30"]) == 0
    assert "removed 1 compiled libraries" in capsys.readouterr().out
    assert not old.exists() and new.exists() and foreign.exists()
    assert jit.prune_cache() == (1, 1000)
    assert not new.exists() and foreign.exists()


def test_cache_rejects_a_negative_age(tmp_path, monkeypatch, capsys):
    from getup import cli

    monkeypatch.setenv("GETUP_CACHE_DIR", str(tmp_path))
    with pytest.raises(SystemExit) as exc:
        cli.main(["cache", "--older-than", "-1"])
    assert exc.value.code == 2
    assert "--older-than: days must be >= 0" in capsys.readouterr().err


def test_cache_command_on_an_unusable_directory_exits_2(tmp_path, monkeypatch, capsys):
    from getup import cli

    blocker = tmp_path / "file"
    blocker.write_text("a file where the cache directory should be")
    monkeypatch.setenv("GETUP_CACHE_DIR", str(blocker / "jit"))
    assert cli.main(["cache"]) == 2
    assert "cannot create the cache directory" in capsys.readouterr().err
