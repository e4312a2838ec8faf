"""Shared fixtures for the Python tests: where the build is, and small training logs."""
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("DRL_BUILD", ROOT / "build"))
BIN = BUILD / "bin"
sys.path.insert(0, str(ROOT / "tools"))


def run(cmd, **kw):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)


def program(name):
    """The build's program bin/NAME; fails the test (not skips it) when it is not built."""
    exe = BIN / name
    if not exe.exists():
        pytest.fail(f"{exe} missing: build first (make)")
    return exe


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
