"""drl-avr-profile with drl-avrprof: a cycle profile of the robot's greedy decisions."""
import os
import re
import sys

from conftest import BIN, ROOT, run, tool

PROFILE = tool("drl-avr-profile")


def make_policy(tmp_path):
    q, p = tmp_path / "p.qtab", tmp_path / "p.pol"
    assert run([BIN / "drl-polgen", "drl-ballpush", 7, q]).returncode == 0
    r = run([BIN / "drl-export", q, p])
    assert r.returncode == 0, r.stderr
    st = tmp_path / "states.txt"
    st.write_text("0.5 0.1 -0.1 0.02\n0.2 -0.3 0.4 -0.1\n0.9 0.0 0.0 0.0\n0.05 0.7 -0.7 0.15\n")
    return p, st


def table(out):
    return {m.group(1): int(m.group(2))
            for m in re.finditer(r"^(\S+)\s+(\d+)\s+[\d.]+%$", out, re.M)}


def test_profile_of_decisions(tmp_path):
    pol, st = make_policy(tmp_path)
    r = run([sys.executable, PROFILE, pol, st, "-n", 4, "--out", tmp_path / "a"])
    assert r.returncode == 0, r.stderr
    # The profiler's own check: a call of exactly 10 000 cycles plus its 4-cycle return.
    assert "calibration 10004 cycles as expected" in r.stdout
    per = int(re.search(r"cycles per decision: (\d+)", r.stdout).group(1))
    fns = table(r.stdout)
    assert "qeval_eval_fast" in fns and "qeval_decide" in fns and "qeval_open" not in fns
    # the function table adds up to the per-decision figure (each entry rounded)
    assert abs(sum(fns.values()) - per) <= len(fns)
    assert 5000 < per < 200000
    # --cflags reaches the build: the exact streaming pass instead of the fast path
    r0 = run([sys.executable, PROFILE, pol, st, "-n", 4, "--out", tmp_path / "b",
              "--cflags=-DQEVAL_DECIDE_FAST=0"])
    assert r0.returncode == 0, r0.stderr
    fns0 = table(r0.stdout)
    assert "qeval_eval" in fns0 and "qeval_eval_fast" not in fns0


def test_profile_bad_input(tmp_path):
    pol, st = make_policy(tmp_path)
    bad = tmp_path / "bad.txt"
    bad.write_text("0.1 0.2\n")
    r = run([sys.executable, PROFILE, pol, bad, "--out", tmp_path / "c"])
    assert r.returncode == 1 and "the policy has 4 dimensions" in r.stderr
    r = run([sys.executable, PROFILE, st, st, "--out", tmp_path / "d"])
    assert r.returncode == 1 and "not a .pol file" in r.stderr


def test_profile_without_out_leaves_no_files(tmp_path):
    """Without --out the generated sources and the image's build live in a temporary folder,
    which is gone afterwards."""
    pol, st = make_policy(tmp_path)
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    r = run([sys.executable, PROFILE, pol, st, "-n", 2], env={**os.environ, "TMPDIR": str(tmp)})
    assert r.returncode == 0, r.stderr
    assert "cycles per decision" in r.stdout
    assert list(tmp.iterdir()) == []
