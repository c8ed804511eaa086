"""Figures, animations and the HTML report, on a small synthetic run (N = 12)."""

from __future__ import annotations

import base64
import io
import json
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from PIL import Image

from getup.io.runs import read_run
from getup.viz.animate import write_animation
from getup.viz.common import (
    FINAL_COLOR,
    body,
    contact_on,
    frames_of,
    on_intervals,
)
from getup.viz.plots import FIGURE_NAMES, make_figures, write_figures
from getup.viz.report import write_report
from viz_fixtures import make_run

N, T = 12, 2.0
CHROMIUM = shutil.which("chromium")
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None,
    reason="no `chromium` binary on PATH (apt-get install chromium; .ci/run installs it), "
           "so the browser checks of the report are skipped")


@pytest.fixture(scope="module")
def run(synthetic_run_dir: Path):
    return read_run(synthetic_run_dir)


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

def test_write_figures_png_and_svg(run, tmp_path: Path) -> None:
    paths = write_figures(run, tmp_path / "figs")
    assert [p.name for p in paths] == [f"{n}.{e}" for n in FIGURE_NAMES for e in ("png", "svg")]
    for path in paths:
        data = path.read_bytes()
        assert len(data) > 2000, path
        if path.suffix == ".png":
            assert data.startswith(b"\x89PNG\r\n\x1a\n")
            assert _png_std(data) > 10.0, f"{path} looks blank"
        else:
            assert b"<svg" in data[:2000]


def test_figures_content(run, tmp_path: Path) -> None:
    figs = make_figures(run)
    try:
        strip = figs["frames"].axes[0]
        colors = {line.get_color() for line in strip.get_lines()}
        assert FINAL_COLOR in colors and "#d62728" in colors  # final over warm start
        angle_labels = [t.get_text() for t in figs["angles"].axes[0].get_legend().get_texts()]
        assert angle_labels[:5] == ["q1 ankle", "q2 knee", "q3 hip", "q4 shoulder", "q5 elbow"]
        torque_levels = {round(float(line.get_ydata()[0]), 6)
                         for line in figs["torques"].axes[0].get_lines()
                         if line.get_linestyle() == ":" and len(line.get_ydata())}
        assert {150.0, -150.0, 40.0, -40.0} <= torque_levels
        # timeline + one panel per contact in F = {1, 4, 5} + foot forces + centre of pressure
        axes = figs["contacts"].axes
        assert len(axes) == 1 + 3 + 2
        assert [t.get_text() for t in axes[0].get_yticklabels()] == ["1 knee", "4 elbow", "5 hand"]
        assert axes[-1].get_ylabel() == "CoP x, m"
    finally:
        for fig in figs.values():
            plt.close(fig)


def test_figures_without_warm_or_contacts(tmp_path: Path) -> None:
    r = read_run(make_run(tmp_path / "plain", N=5, warm=False, contacts=(), stages="1S"))
    paths = write_figures(r, tmp_path / "figs")
    assert len(paths) == 8 and all(p.stat().st_size > 1000 for p in paths)


def test_contact_intervals_and_threshold(run) -> None:
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    assert on_intervals(np.array([0, 1, 1, 0, 1], bool), t) == [(1.0, 3.0), (4.0, 5.0)]
    assert on_intervals(np.zeros(5, bool), t) == []
    on = contact_on(run)
    fn = run.traj["fc"][:, :, 1]
    assert np.array_equal(on, fn > 0.05 * body(run).weight)
    assert on[:, 0].any() and not on[:, 1].any()  # knee pushes, hip is not in F


def test_resampled_frames_match_nodes(run) -> None:
    frames = frames_of(run, fps=(N + 1) / T)  # resampling at the node times themselves
    assert len(frames) == N + 1
    np.testing.assert_allclose(frames.P, run.traj["P"], atol=1e-9)
    np.testing.assert_allclose(frames.warm, run.warm["P"], atol=1e-9)


# ---- animations ----------------------------------------------------------------------------

def test_gif_has_one_frame_per_node_and_lasts_T(run, tmp_path: Path) -> None:
    path = write_animation(run, tmp_path / "a.gif", "gif", dpi=50)
    with Image.open(path) as im:
        assert im.n_frames == N + 1
        total = 0
        for k in range(im.n_frames):
            im.seek(k)
            total += im.info["duration"]
    assert abs(total - 1000 * T) <= 10


def test_gif_with_explicit_fps(run, tmp_path: Path) -> None:
    path = write_animation(run, tmp_path / "b.gif", "gif", fps=5, dpi=40)
    with Image.open(path) as im:
        assert im.n_frames == round(T * 5)


def test_mp4_has_one_frame_per_node_and_lasts_T(run, tmp_path: Path) -> None:
    import imageio_ffmpeg

    path = write_animation(run, tmp_path / "a.mp4", "mp4", dpi=50)
    assert path.read_bytes()[4:8] == b"ftyp"
    frames, seconds = imageio_ffmpeg.count_frames_and_secs(str(path))
    assert frames == N + 1
    assert abs(seconds - T) <= 0.1


def test_html_animation_is_self_contained(run, tmp_path: Path) -> None:
    text = write_animation(run, tmp_path / "a.html", "html").read_text()
    dom = _Dom(text)
    assert {"animation", "play-button", "time-slider", "player-data"} <= set(dom.by_id)
    data = json.loads(text.split('id="player-data">')[1].split("</script>")[0])
    assert len(data[0]["P"]) == N + 1 and len(data[0]["warm"]) == N + 1
    assert not re.search(r"""(src|href)\s*=\s*["']?https?:""", text)


def test_bad_animation_arguments(run, tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="format"):
        write_animation(run, tmp_path / "a.avi", "avi")
    with pytest.raises(ValueError, match="fps"):
        write_animation(run, tmp_path / "a.gif", "gif", fps=0)


# ---- report --------------------------------------------------------------------------------

def test_report_structure_and_self_contained(report_path: Path) -> None:
    text = report_path.read_text()
    dom = _Dom(text)
    assert {"summary-table", "animation", "play-button", "time-slider"} <= set(dom.by_id)
    assert "comparison-table" not in dom.by_id  # one run: nothing to compare
    assert dom.by_id["time-slider"]["type"] == "range"
    figures = dom.find("img", "figure")
    assert len(figures) == len(FIGURE_NAMES)
    for img in figures:
        assert img["src"].startswith("data:image/png;base64,")
    png = base64.b64decode(figures[0]["src"].split(",", 1)[1])
    assert _png_std(png) > 10.0
    summary = text.split('id="summary-table"')[1].split("</table>")[0]
    for expected in ("T1", "F+C", "2S", "Solve_Succeeded", "270 + 31 = 301", "3.8.2", "mumps"):
        assert expected in summary
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", text)
    assert "<link" not in text and "@import" not in text and "<script src" not in text


def test_report_compares_several_runs(run, tmp_path: Path) -> None:
    other = read_run(make_run(tmp_path / "t3", N=8, T=1.5, warm=False, contacts=(2, 5),
                              stages="1S", task="T3"))
    text = write_report([run, other], tmp_path / "both.html").read_text()
    dom = _Dom(text)
    assert len(dom.find("img", "figure")) == 2 * len(FIGURE_NAMES)
    assert len(dom.find("option")) == 2  # run selector of the player
    table = text.split('id="comparison-table"')[1].split("</table>")[0]
    assert "<th>t1</th>" in table and "<th>t3</th>" in table
    assert "hip: max fn" in table and "knee: max fn" in table


def _chromium(tmp_path: Path, url: str, *extra: str,
              budget_ms: int = 2000) -> subprocess.CompletedProcess:
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           "--hide-scrollbars", f"--user-data-dir={tmp_path / 'chromium-profile'}",
           f"--virtual-time-budget={budget_ms}", *extra, url]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=90, check=True)


@needs_chromium
def test_report_in_headless_chromium(report_path: Path, tmp_path: Path) -> None:
    url = report_path.resolve().as_uri()
    before = _Dom(_chromium(tmp_path, url, "--dump-dom").stdout)
    assert {"summary-table", "animation", "play-button", "time-slider"} <= set(before.by_id)
    assert len(before.find("img", "figure")) == len(FIGURE_NAMES)
    assert before.by_id["animation"]["data-frame"] == "0"
    # move the slider through the URL fragment: t = 0.5 s is node 3 of 12 (h = 1/6 s)
    after = _Dom(_chromium(tmp_path, url + "#t=0.5", "--dump-dom").stdout)
    assert after.by_id["animation"]["data-frame"] == "3"
    assert after.by_id["animation"]["data-time"] == "0.500"
    assert after.by_id["time-slider"]["value"] == "3"
    assert after.text_of["time-label"].startswith("t = 0.50 s")
    final_before = before.find("polyline", "final")[0]["points"]
    final_after = after.find("polyline", "final")[0]["points"]
    assert final_before != final_after  # the drawn frame changed
    shot = tmp_path / "report.png"
    _chromium(tmp_path, url + "#t=1.0", f"--screenshot={shot}", "--window-size=1200,1000")
    pixels = np.asarray(Image.open(shot).convert("RGB"), dtype=float)
    assert pixels.std() > 10.0, "screenshot is blank"
    blue = np.array([int(FINAL_COLOR[i:i + 2], 16) for i in (1, 3, 5)], dtype=float)
    assert np.sum(np.abs(pixels - blue).max(axis=2) < 25) > 300, "no stick figure drawn"


@needs_chromium
def test_report_play_button_runs_in_real_time(report_path: Path, tmp_path: Path) -> None:
    dom = _Dom(_chromium(tmp_path, report_path.resolve().as_uri() + "#play", "--dump-dom",
                         budget_ms=3000).stdout)
    frame = int(dom.by_id["animation"]["data-frame"])
    assert frame == N  # 3 s of (virtual) time cover the whole T = 2 s motion, with a margin
    assert dom.by_id["play-button"]["data-playing"] == "false"  # stopped at the end


# ---- command line --------------------------------------------------------------------------


def test_contact_threshold_text_matches_the_model() -> None:
    import inspect

    from getup.model.params import load_model
    from getup.viz import common as viz_common

    model = load_model()
    source = inspect.getsource(viz_common)
    text = " ".join(source.split("CONTACT_ON_FRACTION = ")[1].split('"""')[1].split())
    kg = re.search(r"([\d.]+) kg", text)
    assert kg and float(kg.group(1)) == pytest.approx(sum(model.m), abs=0.05), text
    newton = re.search(r"about ([\d.]+) N", text)
    assert newton and float(newton.group(1)) == pytest.approx(
        viz_common.CONTACT_ON_FRACTION * model.weight, abs=0.5), text


def test_report_says_where_a_run_was_interrupted(tmp_path):
    import dataclasses

    from getup.io.runs import read_run
    from getup.viz.report import summary_row
    from viz_fixtures import make_run

    run = read_run(make_run(tmp_path / "run", stages="1S", warm=False))
    stopped = {**run.summary, "interrupted": "at stage 2 (dynamic), outside IPOPT's iterations"}
    assert "interrupted at stage 2 (dynamic)" in summary_row(dataclasses.replace(run,
                                                                                 summary=stopped))


def test_report_gives_the_exact_centre_of_pressure(run) -> None:
    """x_p = (u_1 - h0 ft0) / fn0 (docs/conventions.md), beside the paper's u_1 / fn0."""
    from getup.viz.report import run_metrics

    metrics = run_metrics(run)
    u1, (ft0, fn0) = run.traj["u"][:, 0], run.traj["foot"][:, :2].T
    x_p = (u1 - run.summary["model"]["h0"] * ft0) / fn0
    assert metrics["exact CoP x_p range, m"] == f"{x_p.min():.3g} .. {x_p.max():.3g}"


def test_the_contact_figure_shows_the_exact_centre_of_pressure(run) -> None:
    from getup.viz.common import exact_cop
    from getup.viz.plots import contacts_figure

    fig = contacts_figure(run)
    lines = {ln.get_label(): ln for ln in fig.axes[-1].get_lines()}
    exact = next(ln for label, ln in lines.items() if label.startswith("exact x_p"))
    np.testing.assert_allclose(exact.get_ydata(), exact_cop(run))
    assert any(label.startswith("CoP u1/fn0") for label in lines)
    plt.close(fig)


def test_a_simulation_is_animated_over_its_plan_and_shown_in_the_report(tmp_path) -> None:
    from getup.viz.sim_animation import simulation_frames, write_simulation_animation
    from viz_fixtures import make_simulation

    run_dir = make_run(tmp_path / "run", N=12, T=2.0)
    sim = make_simulation(run_dir, fall={"t": 1.5, "kind": "tip", "detail": "x_p past the toe"})
    shown, frames = simulation_frames(sim, fps=10)
    assert len(frames) == 30 and frames.warm is not None  # 3 s of simulated time at 10 fps
    assert shown.summary["active_contacts"] == [1, 2, 3, 4, 5]
    assert "qp simulation (getup), falls (tip) at 1.50 s" in shown.summary["task"]
    np.testing.assert_allclose(frames.foot[:, 2], 0.05)  # the foot's arrow at x_p
    gif = write_simulation_animation(sim, fmt="gif", fps=10)
    with Image.open(gif) as im:
        assert im.n_frames == 30
    html = (write_report([read_run(run_dir)], tmp_path / "r.html")).read_text()
    assert "<h2>Simulations</h2>" in html and 'id="sim-table-0"' in html
    assert "failed: tip at 1.50 s" in html


def test_every_file_getup_draws_carries_its_mark(run, tmp_path: Path) -> None:
    """The mark by which --force knows getup's own outputs (getup.io.outputs.marked)."""
    from getup.io.outputs import marked
    from getup.viz.plots import write_frame_strip

    paths = [write_animation(run, tmp_path / f"a.{fmt}", fmt, dpi=40) for fmt in
             ("gif", "mp4", "html")]
    paths += write_figures(run, tmp_path / "figs")
    paths += [write_report([run], tmp_path / "r.html"),
              write_frame_strip(run, tmp_path / "s.pdf")]
    assert [p.name for p in paths if not marked(p)] == []
    with pytest.raises(ValueError, match="exists"):
        write_animation(run, tmp_path / "a.gif", "gif")
    assert write_animation(run, tmp_path / "a.gif", "gif", dpi=40, force=True).is_file()
