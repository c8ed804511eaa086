"""`getup solve --warm-start RUN`: a refusal is one line naming the flag, exit 2."""

import json

from cli_helpers import run_cli


def test_another_start_pose_is_refused_with_exit_2(solve_small, tmp_path, capsys):
    _, run = solve_small("T1", N=30)
    out = tmp_path / "refused"
    code, _, err = run_cli(["solve", "T3", "--N", "30", "--warm-start", str(run),
                            "--out", str(out)], capsys)
    assert code == 2
    assert "--warm-start" in err and "start pose" in err and "Traceback" not in err
    assert not out.exists()


def test_a_warm_start_writes_the_final_stage_and_its_multipliers(solve_small, tmp_path,
                                                                 capsys):
    _, run = solve_small("T1", N=30)
    out = tmp_path / "warm"
    code, text, _ = run_cli(["solve", "T1", "--N", "30", "--set", "weights.qd=0.15",
                             "--warm-start", str(run), "--out", str(out), "--quiet"], capsys)
    assert code == 0 and "warm-started from" in text
    s = json.loads((out / "summary.json").read_text())
    assert s["strategy"]["warm_start"]["run"] == str(run)
    assert (out / "multipliers.npz").exists()
