"""``getup export --mjcf`` and ``getup simulate --engine``: bad input is one line, exit 2,
nothing written."""

import json
import shutil

import mujoco

from cli_helpers import run_cli


def test_export_writes_an_mjcf_mujoco_loads(synthetic_run_dir, tmp_path, capsys):
    out = tmp_path / "body.xml"
    code, stdout, _ = run_cli(["export", str(synthetic_run_dir), "--mjcf", str(out)], capsys)
    assert code == 0 and stdout.strip() == str(out)
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.nq == 8 and model.nu == 5
    code, _, err = run_cli(["export", str(synthetic_run_dir), "--mjcf", str(out),
                            "--geometry", "capsules"], capsys)
    assert code == 2 and "--force" in err and len(err.strip().splitlines()) == 1
    assert "link1" not in out.read_text()     # untouched
    code, _, _ = run_cli(["export", str(synthetic_run_dir), "--mjcf", str(out),
                          "--geometry", "capsules", "--force"], capsys)
    assert code == 0 and "link1" in out.read_text()


def test_bad_input_is_one_line_and_exit_2(synthetic_run_dir, tmp_path, capsys):
    run = str(synthetic_run_dir)
    cases = [
        (["simulate", run, "--engine", "bullet"], "--engine"),
        (["simulate", run, "--geometry", "capsules"], "--geometry"),
        (["simulate", run, "--engine", "mujoco", "--geometry", "mesh"], "--geometry"),
        (["simulate", run, "--engine", "mujoco", "--contact", "sharp"], "--contact"),
        (["export", run, "--mjcf", str(tmp_path / "no" / "m.xml")], "--mjcf"),
        (["export", run, "--mjcf", str(tmp_path)], "--mjcf"),
    ]
    for args, flag in cases:
        code, _, err = run_cli(args, capsys)
        assert code == 2, args
        assert len(err.strip().splitlines()) == 1 and flag in err, (args, err)
    assert not (synthetic_run_dir / "sim").exists() or not any(
        (synthetic_run_dir / "sim").iterdir())


def test_a_body_mujoco_cannot_take(synthetic_run_dir, tmp_path, capsys):
    bad = tmp_path / "bad"
    shutil.copytree(synthetic_run_dir, bad)
    summary = json.loads((bad / "summary.json").read_text())
    summary["model"]["I"][2] = 0.0
    (bad / "summary.json").write_text(json.dumps(summary))
    for args in (["simulate", str(bad), "--engine", "mujoco"],
                 ["export", str(bad), "--mjcf", str(tmp_path / "m.xml")]):
        code, _, err = run_cli(args, capsys)
        assert code == 2 and "I[2]" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "m.xml").exists() and not (bad / "sim").exists()


def test_sensor_flags_need_mujoco(synthetic_run_dir, capsys):
    run = str(synthetic_run_dir)
    for args, flag in ((["--noise"], "--noise"), (["--delay", "1"], "--delay"),
                       (["--engine", "mujoco", "--delay", "3"], "--delay")):
        code, _, err = run_cli(["simulate", run, *args], capsys)
        assert code == 2 and flag in err and len(err.strip().splitlines()) == 1
