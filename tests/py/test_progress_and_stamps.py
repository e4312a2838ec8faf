"""Long runs report progress (one updating line on a terminal, plain lines otherwise), and the
logs carry real time: training records at the wall-clock time they were produced, evaluation
steps one simulated control period apart, so lcm-logplayer replays them in sensible time."""
import os
import pty
import re
import shutil
import subprocess
import time

import pytest

from conftest import BIN, ROOT, run, stop_process
from decrl import logs as drl_logs

# (before the first episode ends there is no mean return yet)
LINE = re.compile(r"drl-train: mcar3d crl9: runs (\d+)/2, episodes (\d+)/24(, mean return "
                  r"-?\d+\.\d, goals \d+ % \(last \d+ episodes\))?, elapsed (\d+ s|\d+ min \d+ s), "
                  r"ETA (\d+ s|\d+ min \d+ s|\?)")
TRAIN = [BIN / "drl-train", "--problem", "mcar3d", "--scheme", "crl9", "--runs", 2,
         "--episodes", 12, "--jobs", 1]


def test_plain_progress_lines_when_stderr_is_not_a_terminal(tmp_path):
    r = run([*TRAIN, "--log", tmp_path / "t.lcmlog"],
            env={**os.environ, "DRL_PROGRESS_S": "0.2"})
    assert r.returncode == 0, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if "episodes" in ln and "ETA" in ln]
    assert "\r" not in r.stderr
    assert len(lines) >= 2, r.stderr  # periodic lines, then the final one
    done = [int(LINE.fullmatch(ln).group(2)) for ln in lines]
    assert done == sorted(done) and done[-1] == 24
    last = LINE.fullmatch(lines[-1])
    assert last.group(1) == "2" and last.group(3) and lines[-1].endswith("ETA 0 s")


def test_quiet_means_no_progress(tmp_path):
    r = run([*TRAIN[:-4], "--episodes", 3, "--quiet", "--log", tmp_path / "t.lcmlog"],
            env={**os.environ, "DRL_PROGRESS_S": "0.1"})
    assert r.returncode == 0 and "ETA" not in r.stderr


def test_one_updating_line_on_a_terminal(tmp_path):
    master, slave = pty.openpty()
    p = subprocess.Popen([str(c) for c in [*TRAIN, "--log", tmp_path / "t.lcmlog"]],
                         stdout=subprocess.DEVNULL, stderr=slave)
    os.close(slave)
    out = b""
    try:
        while True:
            try:
                chunk = os.read(master, 4096)
            except OSError:
                break
            if not chunk:
                break
            out += chunk
        p.wait(timeout=60)
    finally:
        stop_process(p)
        os.close(master)
    assert p.returncode == 0
    text = out.decode()
    updates = [u for u in text.split("\r") if "ETA" in u]
    assert len(updates) >= 2, text
    # every update rewrites the same line (cleared to its end), and only the last ends it
    assert all(u.rstrip("\r\n").endswith("\x1b[K") for u in updates)
    assert sum(u.count("\n") for u in updates[:-1]) == 0
    assert LINE.fullmatch(updates[-1].strip().replace("\x1b[K", ""))


def test_drl_eval_progress(tmp_path):
    r = run([BIN / "drl-eval", "--problem", "mcar3d", "--random", "crl5", "--episodes", 3],
            env={**os.environ, "DRL_PROGRESS_S": "0.1"})
    assert r.returncode == 0, r.stderr
    assert re.search(r"drl-eval: mcar3d crl5: evaluating a random policy, episodes 3/3, goals "
                     r"\d+\.\d % of 3, elapsed \d+ s, ETA 0 s", r.stderr), r.stderr


def test_reproduce_script_stages(tmp_path):
    """Stage lines [k/N], and OUT taken relative to the caller's folder."""
    r = run([ROOT / "tools" / "reproduce_mcar3d.sh", "out", "--runs", 1, "--episodes", 2],
            cwd=tmp_path, env={**os.environ, "MCAR3D_EXTRA_SEEDS": ""}, timeout=300)
    assert r.returncode == 0, r.stderr
    stages = re.findall(r"reproduce_mcar3d.sh: \[(\d)/(\d)\] (.*) \(elapsed \d+ min \d\d s"
                        r"(?:, ETA about \d+ min \d\d s)?\)", r.stderr)
    assert len(re.findall("ETA about", r.stderr)) == 3  # from the second stage on
    assert [(k, n) for k, n, _ in stages] == [("1", "4"), ("2", "4"), ("3", "4"), ("4", "4")]
    assert [t for _, _, t in stages] == ["drl-train mcar3d drl", "drl-train mcar3d crl5",
                                        "drl-train mcar3d crl9", "plots and tables"]
    assert f"created directory {tmp_path / 'out'}" in r.stderr
    assert (tmp_path / "out" / "table2.md").is_file()


# ---------------------------------------------------------------- stamps

def decoded(path):
    drl = drl_logs.import_types()
    types = {"DRL_EPISODE": drl.episode_t, "DRL_RUN": drl.run_t, "DRL_EVAL": drl.episode_t,
             "DRL_EVAL_STEP": drl.eval_step_t}
    return [(ch, ts, types[ch].decode(data)) for ch, ts, data in drl_logs.events(str(path))]


def test_training_records_carry_wall_clock_time(tmp_path):
    log = tmp_path / "t.lcmlog"
    t0 = int(time.time() * 1e6)
    r = run([*TRAIN, "--quiet", "--log", log])
    t1 = int(time.time() * 1e6)
    assert r.returncode == 0, r.stderr
    ev = decoded(log)
    assert len(ev) == 2 * 12 + 2
    stamps = [ts for _, ts, _ in ev]
    assert all(ts == m.utime for _, ts, m in ev)
    assert t0 <= stamps[0] and stamps[-1] <= t1
    assert stamps == sorted(stamps)  # one job: the log is in time order
    for run_index in (0, 1):
        eps = [ts for ch, ts, m in ev if ch == "DRL_EPISODE" and m.run == run_index]
        end = [ts for ch, ts, m in ev if ch == "DRL_RUN" and m.run == run_index][0]
        assert len(eps) == 12 and eps[-1] <= end
    # the run record's wall time and its episodes' stamps agree to within the clock's reach
    first_run = [m for ch, _, m in ev if ch == "DRL_RUN"][0]
    eps0 = [ts for ch, ts, m in ev if ch == "DRL_EPISODE" and m.run == 0]
    assert eps0[-1] - eps0[0] <= first_run.wall_s * 1e6 + 1e4


@pytest.mark.parametrize("problem, scheme, period_us", [("ballpush", "drl", 200000),
                                                        ("mcar3d", "crl5", 20000)])
def test_eval_steps_one_control_period_apart(problem, scheme, period_us, tmp_path):
    log = tmp_path / "e.lcmlog"
    t0 = int(time.time() * 1e6)
    r = run([BIN / "drl-eval", "--problem", problem, "--random", scheme, "--episodes", 3,
             "--quiet", "--log", log])
    t1 = int(time.time() * 1e6)
    assert r.returncode == 0, r.stderr
    ev = decoded(log)
    steps = [(ts, m) for ch, ts, m in ev if ch == "DRL_EVAL_STEP"]
    assert t0 <= steps[0][0] <= t1
    gaps = {b[0] - a[0] for a, b in zip(steps, steps[1:])}
    assert gaps == {period_us}
    for ch, ts, m in ev:
        if ch == "DRL_EVAL":  # an episode's record goes with its last step
            last = [s for s, sm in steps if sm.episode == m.episode][-1]
            assert ts == last


def test_lcm_logplayer_replays_a_training_in_its_own_time(tmp_path):
    if not shutil.which("lcm-logplayer"):
        pytest.skip("lcm-logplayer missing (liblcm-bin)")
    log = tmp_path / "t.lcmlog"
    r = run([BIN / "drl-train", "--problem", "mcar3d", "--scheme", "crl5", "--runs", 4,
             "--episodes", 6, "--jobs", 2, "--quiet", "--log", log])
    assert r.returncode == 0, r.stderr
    stamps = [ts for _, ts, _ in drl_logs.events(str(log))]
    span = (max(stamps) - min(stamps)) / 1e6
    t = time.monotonic()
    p = run(["lcm-logplayer", "-l", "memq://", log], timeout=120)
    took = time.monotonic() - t
    assert p.returncode == 0, p.stderr
    # the old synthetic stamps (run x 1e9 us) made 4 runs take 3000 s
    assert span * 0.8 - 0.2 <= took <= span + 3.0, (span, took)
