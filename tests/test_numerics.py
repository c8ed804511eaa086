"""Pinned numerics: one small solve takes the same iterates under other kernel choices."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from getup import numerics


def test_pinned_env_sets_the_pin_and_keeps_other_tunables():
    env = numerics.pinned_env({"GLIBC_TUNABLES": "glibc.malloc.check=3:glibc.cpu.hwcaps=-SSE4_2",
                               "HOME": "/h", "OPENBLAS_CORETYPE": "Haswell"})
    assert env["HOME"] == "/h"
    assert env["OPENBLAS_CORETYPE"] == numerics.PINNED["OPENBLAS_CORETYPE"]
    assert env["GLIBC_TUNABLES"] == f"glibc.malloc.check=3:glibc.cpu.hwcaps={numerics.HWCAPS}"
    assert numerics.started_pinned(env)
    assert not numerics.started_pinned({**env, "OPENBLAS_CORETYPE": "Haswell"})
    assert not numerics.started_pinned({k: v for k, v in env.items() if k != "GLIBC_TUNABLES"})


KERNEL_CHOICES = {
    "default": {},
    "libm without FMA": {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-FMA"},
    "OpenBLAS Sandybridge, NumPy without AVX2": {"OPENBLAS_CORETYPE": "Sandybridge",
                                                "NPY_DISABLE_CPU_FEATURES": "X86_V3"},
}


def _solve(tmp_path, name, extra):
    env = {k: v for k, v in os.environ.items()
           if k not in ("GLIBC_TUNABLES", "NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE",
                        numerics.SWITCH)}
    out = tmp_path / name.replace(" ", "_").replace(",", "")
    subprocess.run([sys.executable, "-m", "getup", "solve", "T1", "--stages", "1S", "--N", "30",
                    "--out", str(out), "--quiet"], env={**env, **extra}, check=True,
                   capture_output=True, timeout=300)
    summary = json.loads((out / "summary.json").read_text())
    with np.load(out / "trajectory.npz") as data:
        arrays = {k: data[k] for k in data.files}
    return summary, arrays


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the pin is Linux's")
def test_one_solve_takes_the_same_iterates_under_every_kernel_choice(tmp_path):
    """T1 1S on N = 30 takes 190 iterations with FMA libm and 176 without, unpinned (an
    AMD EPYC); pinned, every choice gives the same bits."""
    runs = {name: _solve(tmp_path, name, extra) for name, extra in KERNEL_CHOICES.items()}
    ref_summary, ref_arrays = runs["default"]
    assert ref_summary["provenance"]["numerics"]["pinned"] is True
    assert ref_summary["provenance"]["numerics"]["numpy_blas"] == "Nehalem"
    for name, (summary, arrays) in runs.items():
        assert summary["stages"][0]["iterations"] == ref_summary["stages"][0]["iterations"], name
        assert summary["stages"][0]["objective"] == ref_summary["stages"][0]["objective"], name
        for key, value in ref_arrays.items():
            assert np.array_equal(arrays[key], value), (name, key)


def test_a_recipe_built_under_other_numerics_is_another_recipe():
    """The JIT cache holds numbers its building process computed: a pinned process and an
    unpinned one (libm's FMA variants) key their recipes apart."""
    code = "from getup.ocp.jit import source_digest; print(source_digest())"
    pinned = subprocess.run([sys.executable, "-m", "getup.numerics", sys.executable, "-c", code],
                            capture_output=True, text=True, check=True).stdout
    native = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True, env={k: v for k, v in os.environ.items()
                                             if k != "GLIBC_TUNABLES"}).stdout
    assert pinned.strip() and native.strip() and pinned != native


def test_report_asks_each_library_once_a_process(monkeypatch):
    """A second report loads no library with ctypes and reads no /proc file again, once
    every library it names is found."""
    import casadi as ca

    x = ca.SX.sym("x")  # IPOPT's first solver loads MUMPS's OpenBLAS
    ca.nlpsol("s", "ipopt", {"x": x, "f": x * x}, {"print_time": 0, "ipopt.print_level": 0})
    first = numerics.report()
    calls = []
    real = numerics.ctypes.CDLL
    monkeypatch.setattr(numerics.ctypes, "CDLL", lambda *a, **k: calls.append(a) or real(*a, **k))
    real_read = numerics.Path.read_text
    monkeypatch.setattr(numerics.Path, "read_text",
                        lambda self, *a, **k: calls.append(self) or real_read(self, *a, **k))
    monkeypatch.setattr(numerics.Path, "read_bytes",
                        lambda self: calls.append(self) or b"")
    assert numerics.report() == first
    assert first["numpy_blas"] is not None and first["mumps_blas"] is not None
    assert calls == []


def test_report_finds_a_library_loaded_after_its_first_call(monkeypatch):
    """A library not loaded at the first report is looked for again (and then kept)."""
    monkeypatch.setattr(numerics, "_CORES", {})
    maps = {"text": "7f00-7f01 r-xp 0 0:0 0 /usr/lib/libother.so\n"}
    monkeypatch.setattr(numerics.Path, "read_text", lambda self, *a, **k: maps["text"])

    class Lib:
        def __init__(self, path):
            self.path = path
            self.fake_corename = lambda: b"Nehalem"

    loads = []
    monkeypatch.setattr(numerics.ctypes, "CDLL", lambda path: loads.append(path) or Lib(path))
    assert numerics._openblas_core("fake-openblas", "fake_corename") is None
    maps["text"] += "7f02-7f03 r-xp 0 0:0 0 /opt/fake-openblas.so\n"
    assert numerics._openblas_core("fake-openblas", "fake_corename") == "Nehalem"
    assert numerics._openblas_core("fake-openblas", "fake_corename") == "Nehalem"
    assert loads == ["/opt/fake-openblas.so"]
