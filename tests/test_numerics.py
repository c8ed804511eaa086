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
