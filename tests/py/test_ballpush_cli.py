"""Ball-pushing through drl-train and drl-eval, small: logs, the % goals index, best-policy
selection, the random baseline, bad policy files, and the plots on what they wrote."""
import sys

import numpy as np
import pytest

from conftest import BIN, ROOT, run, tool
from decrl import logs as drl_logs


@pytest.fixture(scope="module")
def trained(tmp_path_factory, drl_train):
    d = tmp_path_factory.mktemp("bp")
    for scheme in ("drl", "crl"):
        r = run([drl_train, "--problem", "ballpush", "--scheme", scheme, "--runs", 3,
                 "--episodes", 30, "--quiet", "--log", d / f"{scheme}.lcmlog"])
        assert r.returncode == 0, r.stderr
        assert ("Q memory cells: 6250" if scheme == "drl" else "Q memory cells: 9375") in r.stdout
    return d


def test_index_is_cumulative_percent_of_goals(trained):
    s = drl_logs.load([trained / "drl.lcmlog"])[("ballpush", "drl")]
    expect = 100.0 * np.cumsum(s.goal, axis=1) / np.arange(1, s.nepisodes + 1)
    assert np.allclose(s.paper_index, expect)
    assert s.runs_info[0].q_cells == 6250


def test_eval_best_of_runs_and_random(trained, tmp_path):
    pols = sorted((trained / "policies").glob("drl-run*.qtab"))
    assert len(pols) == 3
    log = tmp_path / "eval.lcmlog"
    r = run([BIN / "drl-eval", "--problem", "ballpush", "--episodes", 20, "--select-episodes",
             5, "--log", log, *pols])
    assert r.returncode == 0, r.stderr
    assert "best policy" in r.stdout and "/20 greedy episodes" in r.stdout
    res = drl_logs.load_eval([log])
    assert len(res) == 1 and len(res[0].goal) == 20 and res[0].policy in (0, 1, 2)
    traj = drl_logs.load_trajectories(log, 2)
    first = traj[0]
    assert first["robot"].shape[1] == 3 and first["ball"].shape[1] == 2
    # Step 0 is the start: the ball 200 mm in front of the goal centre.
    assert first["ball"][0] == pytest.approx([0.55, 0.0], abs=0.02)
    rr = run([BIN / "drl-eval", "--problem", "ballpush", "--random", "crl", "--episodes", 10])
    assert rr.returncode == 0 and "random policy" in rr.stdout
    png = tmp_path / "t.png"
    rp = run([sys.executable, tool("drl-trajectories"), log, "--png", png])
    assert rp.returncode == 0, rp.stderr
    assert png.read_bytes()[:4] == b"\x89PNG"
    # The decision states for drl-export --states: one per non-terminal step, in state units.
    st = tmp_path / "states.txt"
    rs = run([sys.executable, tool("drl-states"), log, "-o", st])
    assert rs.returncode == 0, rs.stderr
    rows = [list(map(float, line.split())) for line in st.read_text().splitlines()]
    full = drl_logs.load_trajectories(log)
    assert len(rows) == sum(len(t["robot"]) - int(t["terminal"]) for t in full.values())
    assert all(len(x) == 4 and 0.0 <= x[0] <= 1.0 for x in rows)  # rho clipped to [0, 1] m
    re_ = run([BIN / "drl-export", "--states", st, pols[0], tmp_path / "p.pol"])
    assert re_.returncode == 0, re_.stderr
    assert f"states: {len(rows)} states" in re_.stdout
    md = tmp_path / "t3.md"
    rt = run([sys.executable, tool("drl-plot"), trained / "drl.lcmlog",
              trained / "crl.lcmlog", "--eval", log, "--table", md])
    assert rt.returncode == 0, rt.stderr
    text = md.read_text()
    assert "75.28" in text and "62.15" in text and "6250 / 6250" in text


def test_eval_refuses_bad_policy(trained, tmp_path):
    good = next((trained / "policies").glob("drl-run*.qtab")).read_bytes()
    bad = tmp_path / "bad.qtab"
    flipped = bytearray(good)
    flipped[len(good) // 2] ^= 0xFF
    bad.write_bytes(bytes(flipped))
    r = run([BIN / "drl-eval", "--problem", "ballpush", "--episodes", 2, bad])
    assert r.returncode == 1
    assert "checksum mismatch" in r.stderr
    r = run([BIN / "drl-eval", "--problem", "mcar3d", "--episodes", 2,
             next((trained / "policies").glob("crl-run*.qtab"))])
    assert r.returncode == 1 and "is a ballpush policy" in r.stderr
    r = run([BIN / "drl-eval", "--problem", "ballpush"])
    assert r.returncode == 2 and "give policy files" in r.stderr
