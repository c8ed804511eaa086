"""Simulations of both engines drawn and compared: a free foot (MuJoCo's ``foot_pose``) is
drawn where it is, a welded one (getup's) at rest, and the report sets the engines side by
side."""

import json
from pathlib import Path

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from getup.io.runs import read_run
from getup.io.sims import read_simulation, write_montecarlo
from getup.viz.animate import _Scene
from getup.viz.common import foot_outline, foot_polygons, force_arrows
from getup.viz.player import player_data
from getup.viz.report import write_report
from getup.viz.sim_animation import simulation_frames, write_simulation_animation
from viz_fixtures import foot_motion, make_run, make_simulation


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory) -> Path:
    """A synthetic run with a getup simulation ``qp`` and a MuJoCo one ``mj`` of qp."""
    run_dir = make_run(tmp_path_factory.mktemp("engines") / "run", N=12, T=2.0)
    make_simulation(run_dir, "qp")
    make_simulation(run_dir, "mj", controller="qp", engine="mujoco",
                    fall={"t": 2.5, "kind": "slip", "detail": "6 mm"})
    return run_dir


def _sole_at(pose: np.ndarray, a0f: float, a0b: float, h0: float) -> np.ndarray:
    """Heel, toe and ankle of a sole frame at [x, z, pitch], written out by hand."""
    x, z, th = pose
    c, s = np.cos(th), np.sin(th)
    return np.array([[x - a0b * c, z - a0b * s], [x + a0f * c, z + a0f * s],
                     [x - h0 * s, z + h0 * c]])


def _chain(model: dict, pose: np.ndarray, q: np.ndarray) -> np.ndarray:
    """O0..O5 with the ankle on the sole frame and theta_1 = pitch + q_1."""
    x, z, th = pose
    points = [np.array([x - model["h0"] * np.sin(th), z + model["h0"] * np.cos(th)])]
    for a, theta in zip(model["a"], th + np.cumsum(q), strict=True):
        points.append(points[-1] + a * np.array([np.cos(theta), np.sin(theta)]))
    return np.array(points)


def test_a_free_foot_and_its_body_are_drawn_at_the_foot_pose(run_dir) -> None:
    shown, frames = simulation_frames(run_dir / "sim" / "mj", fps=10)
    _, a = read_simulation(run_dir / "sim" / "mj")
    model = shown.summary["model"]
    np.testing.assert_allclose(frames.foot_pose, foot_motion(frames.t), atol=2e-4)
    scene = _Scene(shown, frames)
    data = player_data(shown, frames)
    arrows = force_arrows(shown, frames)
    try:
        for k in (0, 7, len(frames) - 1):
            sole = _sole_at(frames.foot_pose[k], model["a0f"], model["a0b"], model["h0"])
            scene.update(k)
            np.testing.assert_allclose(scene.foot.get_xy()[:3], sole, atol=1e-12)
            np.testing.assert_allclose(data["feet"][k], sole, atol=1e-4)  # 0.1 mm rounding
            q = np.array([np.interp(frames.t[k], a["t"], a["q"][:, j]) for j in range(5)])
            np.testing.assert_allclose(frames.P[k], _chain(model, frames.foot_pose[k], q),
                                       atol=1e-12)
            # the foot's reaction starts at x_p along the sole, on the placed sole
            x, z, th = frames.foot_pose[k]
            xp = frames.foot[k, 2]
            np.testing.assert_allclose(arrows[k, 5, :2],
                                       [x + xp * np.cos(th), z + xp * np.sin(th)], atol=1e-12)
    finally:
        plt.close(scene.fig)
    assert "qp simulation (MuJoCo), falls (slip) at 2.50 s" in shown.summary["task"]


def test_the_drawn_body_is_mujocos_own(run_dir) -> None:
    """At each frame the drawn joints and foot are the sites MuJoCo's forward kinematics
    puts at the frame's state (the folder's model.xml)."""
    mujoco = pytest.importorskip("mujoco")
    folder = run_dir / "sim" / "mj"
    shown, frames = simulation_frames(folder, fps=10)
    _, a = read_simulation(folder)
    model = mujoco.MjModel.from_xml_path(str(folder / "model.xml"))
    data = mujoco.MjData(model)
    feet = foot_polygons(shown, frames)
    for k in range(len(frames)):
        data.qpos[:] = [np.interp(frames.t[k], a["t"], col) for col in a["mj_qpos"].T]
        mujoco.mj_kinematics(model, data)
        sites = [data.site(n).xpos[[0, 2]] for n in ("ankle", "O1", "O2", "O3", "O4", "O5")]
        np.testing.assert_allclose(frames.P[k], sites, atol=1e-12)
        ends = [data.site(n).xpos[[0, 2]] for n in ("heel", "toe", "ankle")]
        np.testing.assert_allclose(feet[k], ends, atol=1e-12)


def test_a_welded_foot_draws_as_before(run_dir) -> None:
    shown, frames = simulation_frames(run_dir / "sim" / "qp", fps=10)
    assert frames.foot_pose is None
    rest = foot_outline(shown)
    scene = _Scene(shown, frames)
    try:
        for k in (0, len(frames) - 1):
            scene.update(k)
            np.testing.assert_array_equal(scene.foot.get_xy()[:3], rest)
    finally:
        plt.close(scene.fig)
    data = player_data(shown, frames)
    assert data["feet"] is None and data["foot"] == rest.tolist()
    assert frames.P[0, 0].tolist() == [0.0, shown.summary["model"]["h0"]]
    assert "qp simulation (getup)" in shown.summary["task"]


def test_the_html_animation_of_a_free_foot_moves_the_foot(run_dir, tmp_path) -> None:
    page = write_simulation_animation(run_dir / "sim" / "mj", tmp_path / "a.html", "html", 10)
    text = page.read_text()
    data = json.loads(text.split('id="player-data">')[1].split("</script>")[0])
    assert data[0]["feet"][0] != data[0]["feet"][-1]
    assert 'run.feet[k]' in text  # the player redraws the foot each frame
    assert "light blue: simulated; faint red: plan" in text


def test_the_foot_figure_of_a_free_foot_shows_its_motion(run_dir) -> None:
    from getup.viz.simulation import _foot_figure

    for label, panels in (("qp", 3), ("mj", 5)):
        summary, a = read_simulation(run_dir / "sim" / label)
        fig = _foot_figure(summary, a, read_run(run_dir))
        assert len(fig.axes) == panels
        if label == "mj":
            pitch = fig.axes[4].get_lines()[0]
            np.testing.assert_array_equal(pitch.get_ydata(), a["foot_pose"][:, 2])
        plt.close(fig)


def _montecarlo(run_dir: Path, label: str, engine: str, ok: int, n: int = 4) -> None:
    samples = [{"index": i, "success": i < ok, "fall": None if i < ok else {"kind": "lift"},
                "max_error": 0.1 + i / 100, "final_error": 0.01, "perturbation": {}}
               for i in range(n)]
    write_montecarlo(run_dir / "sim" / label, {
        "run": str(run_dir), "controller": {"kind": "qp"}, "n": n, "seed": 0, "kick": 0.2,
        "success_rate": ok / n, "ci95": [0.1, 0.9], "success_rate_recoverable": None,
        "samples": samples, "falls": {"lift": n - ok}, "plant": {"engine": engine},
        "wall_s": 1.0, "provenance": {}})


def test_the_report_compares_the_engines_side_by_side(run_dir, tmp_path) -> None:
    _montecarlo(run_dir, "mc-mj", "mujoco", 1)
    _montecarlo(run_dir, "mc-qp", "getup", 3)
    from getup.viz.simulation import simulation_figures

    simulation_figures(run_dir / "sim" / "mj")
    html = write_report([read_run(run_dir)], tmp_path / "r.html").read_text()
    table = html.split('id="engines-table-0-qp">')[1].split("</table>")[0]
    rows = table.split("<tr>")[2:]
    assert [r.split("</td>")[0].removeprefix("<td>") for r in rows] == [
        "mj", "qp", "mc-mj", "mc-qp"]
    assert "<td>MuJoCo</td>" in rows[0] and "<td>slip at 2.50 s</td>" in rows[0]
    assert "<td>getup</td>" in rows[1] and "0 (welded)" in rows[1]
    slip = 1e3 * np.max(np.abs(foot_motion(read_simulation(run_dir / "sim" / "mj")[1]["t"])
                               [:, 0]))
    assert f"<td>{slip:.3g}</td>" in rows[0]
    assert "<td>1/4 samples</td>" in rows[2] and "<td>3/4 samples</td>" in rows[3]
    assert 'id="engines-strip-0-qp"' in html and 'id="engines-traces-0-qp"' in html
    assert "<th>engine</th>" in html.split('id="sim-table-0"')[1].split("</thead>")[0]
    assert '<p class="caption">mj (MuJoCo): foot, tracking</p>' in html


def test_no_comparison_with_one_engine(tmp_path) -> None:
    run_dir = make_run(tmp_path / "run", N=12, T=2.0)
    make_simulation(run_dir, "qp")
    make_simulation(run_dir, "mj", controller="tvlqr", engine="mujoco")
    html = write_report([read_run(run_dir)], tmp_path / "r.html").read_text()
    assert 'id="sim-table-0"' in html and "engines-table" not in html


def test_a_diverged_free_foot_still_draws(tmp_path) -> None:
    """A MuJoCo folder whose last state is not finite animates and reports (its finite
    frames framed)."""
    run_dir = make_run(tmp_path / "run", N=12, T=2.0)
    make_simulation(run_dir, "qp")
    folder = make_simulation(run_dir, "mj", controller="qp", engine="mujoco",
                             fall={"t": 2.9, "kind": "diverged", "detail": "nan"})
    with np.load(folder / "simulation.npz") as data:
        arrays = {k: data[k].copy() for k in data.files}
    for key in ("q", "foot_pose", "mj_qpos"):
        arrays[key][-1] = np.nan
    np.savez(folder / "simulation.npz", **arrays)
    gif = write_simulation_animation(folder, fmt="gif", fps=5)
    assert gif.is_file()
    html = write_report([read_run(run_dir)], tmp_path / "r.html").read_text()
    row = html.split('id="engines-table-0-qp">')[1].split("<tr>")[2]
    assert "diverged at 2.90 s" in row and "\u2014" not in row.split("</td>")[7]


def test_the_report_player_plays_each_simulation(run_dir, tmp_path) -> None:
    """The report's player lists the run, then its simulations; a MuJoCo one draws its foot
    where the frame has it (in headless chromium when there is one)."""
    import shutil
    import subprocess

    page = write_report([read_run(run_dir)], tmp_path / "r.html")
    text = page.read_text()
    data = json.loads(text.split('id="player-data">')[1].split("</script>")[0])
    assert [d["name"] for d in data] == ["1. run", "1. run/sim/mj", "1. run/sim/qp"]
    assert data[0]["feet"] is None and data[2]["feet"] is None
    assert "(MuJoCo)" in data[1]["title"] and data[1]["feet"] is not None
    chromium = shutil.which("chromium")
    if chromium is None:
        pytest.skip("no chromium binary on PATH: the drawn page is not checked")
    dom = subprocess.run(
        [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
         f"--user-data-dir={tmp_path / 'profile'}", "--virtual-time-budget=2000",
         "--dump-dom", page.resolve().as_uri() + "#run=1&frame=7"],
        capture_output=True, text=True, timeout=90, check=True).stdout
    foot = dom.split('class="foot"')[0].rsplit("<polygon", 1)[1] + dom.split(
        'class="foot"')[1].split(">")[0]
    points = foot.split('points="')[1].split('"')[0]
    drawn = np.array([[float(v) for v in p.split(",")] for p in points.split()])
    np.testing.assert_allclose(drawn, data[1]["feet"][7], atol=1e-9)
    assert drawn.tolist() != data[1]["feet"][0]


def test_the_film_strip_sets_the_engines_beside_each_other(run_dir) -> None:
    from getup.viz.engines import film_strip

    folders = [(run_dir / "sim" / "mj", "MuJoCo"), (run_dir / "sim" / "qp", "getup")]
    fig = film_strip(folders, n=4)
    try:
        axes = np.array(fig.axes).reshape(2, 4)
        shown, frames = simulation_frames(folders[0][0])
        model = shown.summary["model"]
        for col, t in enumerate(np.linspace(0.0, float(frames.t[-1]), 4)):
            k = int(np.argmin(np.abs(frames.t - t)))
            sole = _sole_at(frames.foot_pose[k], model["a0f"], model["a0b"], model["h0"])
            np.testing.assert_allclose(axes[0, col].patches[-1].get_xy()[:3], sole, atol=1e-12)
            np.testing.assert_array_equal(axes[1, col].patches[-1].get_xy()[:3],
                                          foot_outline(shown))
        assert axes[0, 0].get_ylabel() == "mj\nMuJoCo" and axes[1, 0].get_ylabel() == "qp\ngetup"
    finally:
        plt.close(fig)
