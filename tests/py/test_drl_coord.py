"""drl-coord: the Wilson interval against known values, and the coordination table
from a small experiment laid out as reproduce_coordination.sh lays it out (two seeds)."""
import sys

import pytest

from conftest import ROOT, run, tool

COORD = tool("drl-coord")


def test_wilson_known_values():
    from decrl import stats
    # 8 of 10: Wilson 95 % interval (0.4902, 0.9433); 0 of 20: (0, 0.1611).
    lo, hi = stats.wilson_pct(8, 10)
    assert abs(lo - 49.02) < 0.01 and abs(hi - 94.33) < 0.01
    lo, hi = stats.wilson_pct(0, 20)
    assert abs(lo) < 1e-9 and abs(hi - 16.11) < 0.01
    with pytest.raises(ValueError):
        stats.wilson_pct(0, 0)


def test_table_from_two_seeds(tmp_path, drl_train):
    # Seed 1 as plain log files, seed 2 as experiment folders (what the reproduction writes).
    for seed in (1, 2):
        d = tmp_path / "mcar3d" / f"seed{seed}"
        d.mkdir(parents=True)
        for scheme in ("drl", "drl-lenient", "crl5"):
            where = (["--log", d / f"{scheme}.lcmlog", "--policy-dir", d / "p"] if seed == 1
                     else ["--out", d / scheme])
            r = run([drl_train, "--problem", "mcar3d", "--scheme", scheme, "--runs", 2,
                     "--episodes", 5, "--seed", seed, "--quiet", *where])
            assert r.returncode == 0, r.stderr
    md = tmp_path / "c.md"
    r = run([sys.executable, COORD, tmp_path, "--table", md])
    assert r.returncode == 0, r.stderr
    text = md.read_text()
    rows = [l for l in text.splitlines() if l.startswith("| drl-lenient | ")]
    assert [r.split("|")[2].strip() for r in rows[:2]] == ["1", "2"]
    assert "2 x 5" in text
    assert "meets the bar" in text


def test_empty_folder(tmp_path):
    r = run([sys.executable, COORD, tmp_path, "--table", tmp_path / "c.md"])
    assert r.returncode == 1
    assert "no mcar3d/seedN" in r.stderr
