"""The evaluation tools refuse what does not belong together: a mountain-car evaluation for
ball-pushing training, two problems in one states file, a mountain car on the field, a
policy that the log does not hold."""
import sys

import pytest

from conftest import BIN, run, tool


@pytest.fixture(scope="module")
def evals(tmp_path_factory):
    d = tmp_path_factory.mktemp("ev")
    out = {}
    for prob in ("ballpush", "mcar3d"):
        log = d / f"{prob}.lcmlog"
        r = run([BIN / "drl-eval", "--problem", prob, "--random", "drl", "--episodes", 2,
                 "--log", log])
        assert r.returncode == 0, r.stderr
        out[prob] = log
    bp = d / "bp-train.lcmlog"
    r = run([BIN / "drl-train", "--problem", "ballpush", "--scheme", "drl", "--runs", 1,
             "--episodes", 2, "--quiet", "--log", bp])
    assert r.returncode == 0, r.stderr
    out["train"] = bp
    return out


def test_plot_refuses_an_evaluation_of_another_problem(evals, tmp_path):
    r = run([sys.executable, tool("drl-plot"), evals["train"], "--eval", evals["mcar3d"],
             "--table", tmp_path / "t.md"])
    assert r.returncode == 1 and "of mcar3d, the training logs of ballpush" in r.stderr
    assert not (tmp_path / "t.md").exists()
    ok = run([sys.executable, tool("drl-plot"), evals["train"], "--eval", evals["ballpush"],
              "--table", tmp_path / "t.md"])
    assert ok.returncode == 0, ok.stderr


def test_states_refuse_two_problems_and_a_missing_policy(evals, tmp_path):
    STATES = tool("drl-states")
    r = run([sys.executable, STATES, evals["ballpush"], evals["mcar3d"], "-o", tmp_path / "s"])
    assert r.returncode == 1 and "different problems (ballpush, mcar3d)" in r.stderr
    r = run([sys.executable, STATES, evals["ballpush"], "--policy", 99, "-o", tmp_path / "s"])
    assert r.returncode == 1 and "no steps of policy 99" in r.stderr and "-1" in r.stderr
    assert not (tmp_path / "s").exists()
    r = run([sys.executable, STATES, evals["ballpush"], "--policy", -1, "-o", tmp_path / "s"])
    assert r.returncode == 0, r.stderr
    assert len((tmp_path / "s").read_text().split("\n")[0].split()) == 4


def test_trajectories_refuse_the_mountain_car(evals, tmp_path):
    r = run([sys.executable, tool("drl-trajectories"), evals["mcar3d"], "--png",
             tmp_path / "t.png"])
    assert r.returncode == 1 and "mcar3d, which has no field" in r.stderr
    assert not (tmp_path / "t.png").exists()
