"""Figures, animations, the HTML report and the viz CLI, on a small synthetic run (N = 12)."""

from __future__ import annotations

import io
import json
import shutil
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from getup import cli
from getup.io.runs import read_run
from getup.viz.report import write_report
from viz_fixtures import make_run

N, T = 12, 2.0
CHROMIUM = shutil.which("chromium")
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None,
    reason="no `chromium` binary on PATH (apt-get install chromium; .ci/run installs it), "
           "so the browser checks of the report are skipped")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A two-stage synthetic run with a warm start and torque bounds (read-only in tests)."""
    return make_run(tmp_path_factory.mktemp("runs") / "t1", N=N, T=T,
                    bounds={"u_max": [150.0, 200.0, 200.0, 60.0, 40.0]})


@pytest.fixture(scope="module")
def run(run_dir: Path):
    return read_run(run_dir)


@pytest.fixture(scope="module")
def report_path(run, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_report([run], tmp_path_factory.mktemp("report") / "report.html")


class _Dom(HTMLParser):
    """Start tags of an HTML document: ``by_id`` id -> attrs, ``tags`` (tag, attrs), texts."""

    def __init__(self, text: str) -> None:
        super().__init__()
        self.by_id: dict[str, dict[str, str]] = {}
        self.tags: list[tuple[str, dict[str, str]]] = []
        self.text_of: dict[str, str] = {}
        self._open_id: str | None = None
        self.feed(text)

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        d = {k: v or "" for k, v in attrs}
        self.tags.append((tag, d))
        if "id" in d:
            self.by_id[d["id"]] = d
            self._open_id = d["id"]

    def handle_data(self, data: str) -> None:
        if self._open_id is not None:
            self.text_of[self._open_id] = self.text_of.get(self._open_id, "") + data

    def handle_endtag(self, tag: str) -> None:
        self._open_id = None

    def find(self, tag: str, cls: str | None = None) -> list[dict[str, str]]:
        return [a for t, a in self.tags
                if t == tag and (cls is None or cls in a.get("class", "").split())]


def _png_std(data: bytes) -> float:
    return float(np.asarray(Image.open(io.BytesIO(data)).convert("L"), dtype=float).std())


# ---- figures -------------------------------------------------------------------------------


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
        assert im.n_frames == round(4 * T)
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
    assert err.startswith(f"getup: error: could not write {out}") and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err


def test_cli_unwritable_strip_is_a_one_line_error(run_dir: Path, tmp_path: Path,
                                                  capsys) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    strip = blocker / "strip.png"
    with pytest.raises(SystemExit) as exc:
        cli.main(["plot", str(run_dir), "--out", str(tmp_path / "f"), "--strip", str(strip)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(f"getup: error: could not write {strip}"), err
