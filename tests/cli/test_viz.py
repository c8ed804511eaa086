"""`getup plot`, `animate` and `report`: outputs, and bad input as one-line errors."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from PIL import Image

from getup import cli
from viz_fixtures import make_run


@pytest.fixture(scope="module")
def run_dir(synthetic_run_dir: Path) -> Path:
    return synthetic_run_dir


def _corrupt(run_dir: Path, kind: str) -> None:
    spath = run_dir / "summary.json"
    if kind == "bad-json":
        spath.write_text(spath.read_text()[:-20])
    elif kind == "unknown-format":
        summary = json.loads(spath.read_text())
        summary["format"] = "getup.run/99"
        spath.write_text(json.dumps(summary))
    elif kind == "truncated-trajectory":
        npz = run_dir / "trajectory.npz"
        npz.write_bytes(npz.read_bytes()[:200])
    else:
        (run_dir / "trajectory.npz").unlink()


def test_cli_plot_animate_report(run_dir: Path, tmp_path: Path, capsys,
                                 monkeypatch: pytest.MonkeyPatch) -> None:
    assert cli.main(["plot", str(run_dir), "--out", str(tmp_path / "f"),
                     "--strip", str(tmp_path / "docs" / "T1_frames.png")]) == 0
    printed = capsys.readouterr().out.split()
    assert len(printed) == 9 and all(Path(p).is_file() for p in printed)
    gif = tmp_path / "m.gif"
    assert cli.main(["animate", str(run_dir), "--out", str(gif), "--fps", "4"]) == 0
    assert capsys.readouterr().out.strip() == str(gif)
    with Image.open(gif) as im:
        assert im.n_frames == round(4 * 2.0)  # T = 2 s at 4 fps
    monkeypatch.chdir(tmp_path)
    assert cli.main(["report", str(run_dir), str(run_dir)]) == 0
    assert capsys.readouterr().out.strip() == "report.html"
    assert (tmp_path / "report.html").stat().st_size > 10_000


def test_cli_default_outputs_go_into_the_run(tmp_path: Path, capsys) -> None:
    run_dir = make_run(tmp_path / "r", N=4, warm=False)
    assert cli.main(["animate", str(run_dir), "--format", "html"]) == 0
    assert cli.main(["report", str(run_dir)]) == 0
    out = capsys.readouterr().out.split()
    assert out == [str(run_dir / "animation.html"), str(run_dir / "report.html")]


@pytest.mark.parametrize("command", ["plot", "animate", "report"])
@pytest.mark.parametrize("kind", ["bad-json", "unknown-format", "missing-trajectory",
                                  "truncated-trajectory"])
def test_cli_corrupted_run_exits_2(run_dir: Path, tmp_path: Path, capsys, command: str,
                                   kind: str) -> None:
    bad = tmp_path / "bad"
    shutil.copytree(run_dir, bad)
    _corrupt(bad, kind)
    with pytest.raises(SystemExit) as exc:
        cli.main([command, str(bad)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("getup: error: "), err
    assert "Traceback" not in err
    expected = {"bad-json": "corrupted JSON", "unknown-format": "unknown run format",
                "missing-trajectory": "trajectory.npz",
                "truncated-trajectory": "trajectory"}[kind]
    assert expected in lines[0]


@pytest.mark.parametrize("fps", ["inf", "nan", "0", "-5", "0.5", "101", "1e300"])
def test_cli_animate_rejects_fps_outside_the_range(run_dir: Path, tmp_path: Path, capsys,
                                                    fps: str) -> None:
    out = tmp_path / "a.gif"
    with pytest.raises(SystemExit) as exc:
        cli.main(["animate", str(run_dir), "--fps", fps, "--out", str(out)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("getup: error: --fps: ") and len(err.strip().splitlines()) == 1, err
    assert "allowed range [1, 100]" in err
    assert not out.exists()


def test_cli_animate_help_gives_the_fps_range(capsys) -> None:
    with pytest.raises(SystemExit):
        cli.main(["animate", "--help"])
    assert "frames per second, 1 to 100" in " ".join(capsys.readouterr().out.split())


@pytest.mark.parametrize("command", ["plot", "report"])
def test_cli_unwritable_output_is_a_one_line_error(run_dir: Path, tmp_path: Path, capsys,
                                                   command: str) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    out = blocker / "sub" / ("r.html" if command == "report" else "figs")
    with pytest.raises(SystemExit) as exc:
        cli.main([command, str(run_dir), "--out", str(out)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err == f"getup: error: --out: {out}: {blocker} is a file, not a folder\n", err


def test_cli_unwritable_strip_is_a_one_line_error(run_dir: Path, tmp_path: Path,
                                                  capsys) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    strip = blocker / "strip.png"
    with pytest.raises(SystemExit) as exc:
        cli.main(["plot", str(run_dir), "--out", str(tmp_path / "f"), "--strip", str(strip)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err == f"getup: error: --strip: {strip}: {blocker} is a file, not a folder\n", err
    assert not (tmp_path / "f").exists()  # refused before the figures are written


def test_cli_animates_a_simulation_and_refuses_an_unknown_one(tmp_path, capsys) -> None:
    from viz_fixtures import make_simulation

    run_dir = make_run(tmp_path / "run", N=12, T=2.0)
    make_simulation(run_dir, label="qp")
    assert cli.main(["animate", str(run_dir), "--sim", "qp", "--fps", "5"]) == 0
    assert capsys.readouterr().out.strip() == str(run_dir / "sim" / "qp" / "animation.gif")
    with pytest.raises(SystemExit) as exc:
        cli.main(["animate", str(run_dir), "--sim", "tvlqr"])
    assert exc.value.code == 2
    assert "--sim: 'tvlqr' is not a simulation" in capsys.readouterr().err


@pytest.mark.parametrize(("fmt", "name", "words"), [
    ("gif", "x.xyz", "a gif animation is written to a file ending in .gif, not '.xyz'"),
    ("gif", "x.mp4", "not '.mp4' (.mp4 is the mp4 format's)"),
    ("mp4", "x", "ending in .mp4, not none"),
    ("html", "x.gif", "ending in .html or .htm"),
])
def test_an_animation_file_of_another_suffix_is_refused_before_any_frame(
        run_dir: Path, tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch, fmt, name,
        words) -> None:
    from cli_helpers import run_cli
    from getup.viz import animate

    monkeypatch.setattr(animate, "frames_of", lambda *a: pytest.fail("a frame was drawn"))
    code, _, err = run_cli(["animate", str(run_dir), "--format", fmt, "--out",
                            str(tmp_path / name)], capsys)
    assert code == 2 and err.startswith("getup: error: --out: ") and words in err, err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / name).exists()


@pytest.mark.parametrize(("args", "flag", "words"), [
    (["plot", "--out", "figs", "--strip", "strip.xyz"], "--strip",
     "an image is written in the format of its suffix"),
    (["report", "--out", "r.xyz"], "--out", "a report is written to a .html or .htm file"),
    (["report", "--out", "report"], "--out", "a report is written to a .html or .htm file"),
])
def test_an_output_of_an_unknown_format_is_refused_before_anything_is_written(
        run_dir: Path, tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch, args, flag,
        words) -> None:
    from cli_helpers import run_cli

    monkeypatch.chdir(tmp_path)
    code, _, err = run_cli([args[0], str(run_dir), *args[1:]], capsys)
    assert code == 2 and err.startswith(f"getup: error: {flag}: ") and words in err, err
    assert len(err.strip().splitlines()) == 1 and not any(tmp_path.iterdir())
