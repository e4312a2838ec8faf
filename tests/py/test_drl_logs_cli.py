"""drl-logs as a command: `summary LOG...` (channels, counts, runs, configurations)."""
import re
import sys

import pytest

from conftest import BIN, ROOT, run, tool

CMD = [sys.executable, tool("drl-logs")]


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    d = tmp_path_factory.mktemp("sum")
    r = run([BIN / "drl-train", "--problem", "mcar3d", "--scheme", "crl5", "--runs", 3,
             "--episodes", 4, "--alpha", "0.3", "--seed", 7, "--quiet", "--log", d / "t.lcmlog"])
    assert r.returncode == 0, r.stderr
    r = run([BIN / "drl-eval", "--problem", "mcar3d", "--random", "drl", "--episodes", 2,
             "--quiet", "--log", d / "e.lcmlog"])
    assert r.returncode == 0, r.stderr
    return d


def test_summary_of_a_training_log(logs):
    r = run([*CMD, "summary", logs / "t.lcmlog"])
    assert r.returncode == 0, r.stderr
    out = r.stdout
    assert re.search(r"^  DRL_EPISODE +drl\.episode_t +12$", out, re.M), out
    assert re.search(r"^  DRL_RUN +drl\.run_t +3$", out, re.M), out
    assert "training mcar3d crl5: 3 finished run(s) of 3, 4 episodes each; 12 episode records" in out
    assert "configuration (runs 0-2): preset paper, RBF cores 9x6x9x6, actions per agent 5, " \
           "Q cells 14580" in out  # 9*6*9*6 features x 5 actions
    assert "alpha 0.3, lambda 0.95" in out
    assert re.search(r"time span: .* UTC \.\. .* UTC \(\d+\.\d s\)", out)


def test_summary_of_an_eval_log_and_several_logs(logs):
    r = run([*CMD, "summary", logs / "t.lcmlog", logs / "e.lcmlog"])
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("MB,") == 2
    assert re.search(r"^  DRL_EVAL +drl\.episode_t +2$", r.stdout, re.M)
    assert "evaluation mcar3d drl random policy: 2 episodes" in r.stdout


def test_summary_errors(tmp_path):
    (tmp_path / "x.txt").write_text("not a log")
    r = run([*CMD, "summary", tmp_path / "x.txt"])
    assert r.returncode == 1 and "not an LCM log" in r.stderr and "Traceback" not in r.stderr
    r = run([*CMD, "summary", tmp_path / "missing.lcmlog"])
    assert r.returncode == 1 and "no such file" in r.stderr
    r = run([*CMD, "summary"])
    assert r.returncode == 2 and "usage" in r.stderr
    r = run([*CMD])
    assert r.returncode == 2 and "usage" in r.stderr
    r = run([*CMD, "frobnicate"])
    assert r.returncode == 2 and "invalid choice: 'frobnicate'" in r.stderr


def test_executable_and_still_a_library():
    assert (tool("drl-logs")).stat().st_mode & 0o111
    from decrl import logs as drl_logs
    assert callable(drl_logs.load) and callable(drl_logs.main)


def test_logs_into_a_dataframe(tmp_path, drl_train):
    """frame(): one row per episode (or run); the values are the logged episodes', and a
    run's final window mean equals the final performance drl-train wrote in its manifest."""
    import json
    from decrl import logs as drl_logs
    out = tmp_path / "e"
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", 2,
             "--episodes", 12, "--quiet", "--out", out])
    assert r.returncode == 0, r.stderr
    df = drl_logs.frame(out)
    assert len(df) == 2 * 12
    assert list(df.groupby("run")["episode"].max()) == [12, 12]
    runs = drl_logs.frame([out], per="run")
    assert len(runs) == 2
    man = json.loads((out / "manifest.json").read_text())
    w = drl_logs.final_window(12)
    last = df[df.episode > 12 - w].groupby("run")["paper_index"].mean()
    assert abs(last.mean() - man["summary"]["final_index"]) < 1e-3
    assert list(runs.final_index.round(6)) == list(last.round(6))
    # agent columns are numbers, the index a float, the run an integer
    assert df["paper_index"].dtype.kind == "f" and df["run"].dtype.kind in "iu"
    assert (df["steps"] > 0).all()


def test_a_cut_or_damaged_log_is_reported(tmp_path, small_logs):
    """The events before the damage are used and the damage is said, with its offset."""
    LOGS = tool("drl-logs")
    data = small_logs[0].read_bytes()
    whole = run([sys.executable, LOGS, "summary", small_logs[0]])
    assert whole.returncode == 0 and "warning" not in whole.stderr
    cut = tmp_path / "cut.lcmlog"
    cut.write_bytes(data[:len(data) // 2])
    r = run([sys.executable, LOGS, "summary", cut])
    assert r.returncode == 0, r.stderr
    n_whole = int(r.stdout.split(" messages")[0].rsplit(" ", 1)[1])
    assert 0 < n_whole
    # the tail starts where the last whole event ends: count the sync words before it
    at = int(r.stderr.split("from offset ")[1].split(",")[0])
    assert data[:at].count(b"\xed\xa1\xda\x01") == n_whole and at < len(data) // 2
    assert f"last {len(data) // 2 - at} byte(s)" in r.stderr
    head = tmp_path / "head.lcmlog"
    head.write_bytes(data[:100])
    r = run([sys.executable, LOGS, "summary", head])
    assert "could not be read" in r.stderr and "0 whole event(s)" in r.stderr
    flipped = bytearray(data)
    i = data.find(b"\xed\xa1\xda\x01", len(data) // 3)
    flipped[i] ^= 0xFF
    bad = tmp_path / "flipped.lcmlog"
    bad.write_bytes(bytes(flipped))
    r = run([sys.executable, LOGS, "summary", bad])
    # LCM's reader checks that an event is followed by a sync word, so the event before the
    # damage is refused too: what is used ends at or before the damaged word
    at = int(r.stderr.split("from offset ")[1].split(",")[0])
    n_whole = int(r.stdout.split(" messages")[0].rsplit(" ", 1)[1])
    assert at <= i and data[:at].count(b"\xed\xa1\xda\x01") == n_whole
    assert f"{len(data) - at} byte(s)" in r.stderr
