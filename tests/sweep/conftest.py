"""Fixtures of the sweep tests: small specs of quick solves (T4, 2S, N = 30)."""

from __future__ import annotations

from pathlib import Path

import pytest

TINY = """name = "tiny"
[base]
task = "T4"
strategy = "A:F+C:2S"
set = {{ N = 30 }}
[grid]
"contact.mu" = {mus}
[resources]
timeout = 300
reports = 1
"""


@pytest.fixture
def tiny_spec(tmp_path) -> Path:
    """Two items: T4 at N = 30 with mu = 0.9 and 1.0 (poses recomputed)."""
    path = tmp_path / "tiny.toml"
    path.write_text(TINY.format(mus="[0.9, 1.0]"))
    return path


@pytest.fixture
def spec_of(tmp_path):
    """``spec_of(mus)``: a tiny spec with one item per friction coefficient."""

    def make(mus: list[float]) -> Path:
        path = tmp_path / "tiny.toml"
        path.write_text(TINY.format(mus=mus))
        return path

    return make
