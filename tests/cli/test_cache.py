"""`getup cache`: what the JIT cache holds, pruning it, and an unusable cache directory."""

import pytest

from getup import cli
from getup.ocp import jit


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
    monkeypatch.setenv("GETUP_CACHE_DIR", str(tmp_path))
    with pytest.raises(SystemExit) as exc:
        cli.main(["cache", "--older-than", "-1"])
    assert exc.value.code == 2
    assert "--older-than: days must be >= 0" in capsys.readouterr().err


def test_cache_command_on_an_unusable_directory_exits_2(tmp_path, monkeypatch, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("a file where the cache directory should be")
    monkeypatch.setenv("GETUP_CACHE_DIR", str(blocker / "jit"))
    with pytest.raises(SystemExit) as exc:
        cli.main(["cache"])
    assert exc.value.code == 2
    assert "GETUP_CACHE_DIR: cannot create the cache directory" in capsys.readouterr().err


def test_a_solve_with_an_unusable_cache_is_refused_before_any_work(tmp_path, monkeypatch,
                                                                   capsys):
    from cli_helpers import run_cli

    monkeypatch.setenv("GETUP_CACHE_DIR", str(tmp_path / "file"))
    (tmp_path / "file").write_text("")
    code, _, err = run_cli(["solve", "T1", "--N", "20", "--out", str(tmp_path / "run"),
                            "--quiet"], capsys)
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "GETUP_CACHE_DIR: cannot create the cache directory" in err, err
    assert not (tmp_path / "run").exists()
