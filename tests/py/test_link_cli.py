"""drl-link as a program: usage errors, and the robot stopped on SIGINT/SIGTERM (a pty here)."""
import os
import signal
import subprocess
import time

import pytest

from conftest import BIN, program, run, stop_process


@pytest.fixture(scope="module")
def drl_link():
    return program("drl-link")


def test_help_and_usage(drl_link):
    r = run([drl_link, "--help"])
    assert r.returncode == 0 and "--mode onboard" in r.stdout and "--units-per-mps" in r.stdout
    r = run([drl_link])
    assert r.returncode == 2 and "--port" in r.stderr
    r = run([drl_link, "--port", "/tmp/x", "--mode", "fast"])
    assert r.returncode == 2 and "onboard, host" in r.stderr
    r = run([drl_link, "--port", "/tmp/x", "--mode", "host"])
    assert r.returncode == 2 and "--policy" in r.stderr


def read_for(fd, seconds):
    out, t = b"", time.monotonic() + seconds
    while time.monotonic() < t:
        try:
            out += os.read(fd, 4096)
        except (BlockingIOError, OSError):
            time.sleep(0.01)
    return out


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_stop_sent_on_signal(drl_link, tmp_path, sig):
    master, slave = os.openpty()
    port = tmp_path / "robot"
    os.symlink(os.ttyname(slave), port)  # slave kept open here: the pty lives meanwhile
    os.set_blocking(master, False)
    p = subprocess.Popen([str(drl_link), "--port", str(port), "--lcm", "memq://"],
                         stderr=subprocess.PIPE, text=True)
    try:
        first = read_for(master, 0.5)
        assert first.startswith(b"[s]")  # stopped on open: no tracking yet
        p.send_signal(sig)
        p.wait(5)
        last = read_for(master, 0.3)
        assert b"[s]" in last
        assert p.returncode == 0
        assert "stops" in p.stderr.read()
    finally:
        stop_process(p)
        os.close(master)
        os.close(slave)
