"""Shared fixtures for the Python tests: where the build is, and small training logs."""
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("DRL_BUILD", ROOT / "build"))
BIN = BUILD / "bin"
# The package's console scripts (drl-plot, drl-sweep, ...) beside the venv's python.
SCRIPTS = Path(sys.executable).parent


def tool(name):
    """The installed console script NAME (pyproject.toml's [project.scripts])."""
    return SCRIPTS / name


def run(cmd, **kw):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)


def program(name):
    """The build's program bin/NAME; fails the test (not skips it) when it is not built."""
    exe = BIN / name
    if not exe.exists():
        pytest.fail(f"{exe} missing: build first (make)")
    return exe


def start_mcar3d_training(drl_train, scheme, runs, *output):
    """drl-train on the 3-D mountain car in the background (40 episodes a run, one job, quiet),
    writing where `output` says (--log FILE or --out FOLDER); the caller stops it."""
    cmd = [drl_train, "--problem", "mcar3d", "--scheme", scheme, "--runs", runs, "--episodes", 40,
           "--jobs", 1, "--quiet", *output]
    return subprocess.Popen([str(c) for c in cmd], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)


def stop_process(proc, grace=1.0):
    """Ends a helper a test started: SIGTERM, SIGKILL if it has not ended `grace` s later, and
    waits for it either way (a test leaves nothing running, whatever it asserted)."""
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(grace)
        except subprocess.TimeoutExpired:
            proc.kill()
    proc.wait()


def wait_until(proc, ready, timeout, every=0.05):
    """Polls ready() every `every` s until it is true, proc ends or `timeout` s have passed;
    returns ready()'s last answer."""
    deadline = time.monotonic() + timeout
    while True:
        ok = ready()
        if ok or proc.poll() is not None or time.monotonic() >= deadline:
            return ok
        time.sleep(every)


@pytest.fixture(scope="session")
def drl_train():
    return program("drl-train")


@pytest.fixture(scope="session")
def small_logs(tmp_path_factory, drl_train):
    """Three schemes x 3 runs x 8 episodes of the 3-D mountain car."""
    d = tmp_path_factory.mktemp("mcar3d")
    logs = []
    for scheme in ("drl", "crl5", "crl9"):
        log = d / f"{scheme}.lcmlog"
        r = run([drl_train, "--problem", "mcar3d", "--scheme", scheme, "--runs", 3,
                 "--episodes", 8, "--quiet", "--log", log])
        assert r.returncode == 0, r.stderr
        logs.append(log)
    return logs
