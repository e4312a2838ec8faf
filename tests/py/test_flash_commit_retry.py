"""drl-flash against a scripted robot on a pty: the first COMMIT's reply comes after the client
gave up on it, so the client retries; the robot, already done, answers the retry with -22 (no
upload begun). The upload did go through, and drl-flash must find that out with its verify
step (INFO) instead of reporting a refusal; if the robot does not run the file, -22 stands."""
import binascii
import os
import struct
import threading
import time
import tty

import pytest

from conftest import BIN, run


def frame(typ, seq, payload):
    body = bytes([len(payload), typ, seq]) + payload
    crc = binascii.crc_hqx(body, 0xFFFF)
    return b"\xa5\x5a" + body + struct.pack("<H", crc)


class FakeRobot(threading.Thread):
    def __init__(self, commit_works):
        super().__init__(daemon=True)
        self.master, slave = os.openpty()
        tty.setraw(slave)
        self.slave = slave
        self.path = os.ttyname(slave)
        self.commit_works = commit_works
        self.buf = bytearray()
        self.data = bytearray()
        self.live = None
        self.commits = 0
        self.stop = False

    def info(self):
        b = bytearray(68)
        b[1], b[2], b[3] = 1, 1, 1
        b[5] = 0xFF if self.live is None else 0
        if self.live is not None:
            struct.pack_into("<III", b, 8, 1, len(self.live), struct.unpack("<I", self.live[-4:])[0])
        struct.pack_into("<I", b, 20, 22272)
        return bytes(b)

    def handle(self, typ, seq, p):
        reply = typ | 0x80
        if typ == 0x01:
            out = self.info()
        elif typ == 0x10:
            self.data = bytearray()
            out = b"\x00" + struct.pack("<I", 22272)
        elif typ == 0x11:
            self.data += p[4:]
            out = b"\x00" + struct.pack("<I", len(self.data))
        elif typ == 0x12:
            self.commits += 1
            if self.commits == 1:
                if self.commit_works:
                    self.live = bytes(self.data)
                time.sleep(5.4)  # past drl-flash's 5 s commit timeout
                out = b"\x00\x00" + struct.pack("<I", 1)
            else:
                out = b"\xea"  # -22: no upload begun
        else:
            out = b"\xf3"
        os.write(self.master, frame(reply, seq, out))

    def run(self):
        while not self.stop:
            try:
                self.buf += os.read(self.master, 4096)
            except OSError:
                return
            while True:
                i = self.buf.find(b"\xa5\x5a")
                if i < 0 or len(self.buf) < i + 7:
                    break
                n = self.buf[i + 2]
                if len(self.buf) < i + 7 + n:
                    break
                typ, seq = self.buf[i + 3], self.buf[i + 4]
                p = bytes(self.buf[i + 5:i + 5 + n])
                del self.buf[:i + 7 + n]
                self.handle(typ, seq, p)


@pytest.fixture(scope="module")
def pol(tmp_path_factory):
    d = tmp_path_factory.mktemp("retry")
    assert run([BIN / "drl-polgen", "drl-ballpush", 3, d / "a.qtab"]).returncode == 0
    assert run([BIN / "drl-export", d / "a.qtab", d / "a.pol"]).returncode == 0
    return d / "a.pol"


@pytest.mark.parametrize("works", [True, False])
def test_retried_commit(pol, works):
    robot = FakeRobot(works)
    robot.start()
    r = run([BIN / "drl-flash", "--quiet", "--port", robot.path, "--timeout", "1000", pol],
            timeout=60)
    assert robot.commits == 2  # the first reply was late: the commit was retried
    if works:
        assert r.returncode == 0 and "uploaded and verified" in r.stdout, r.stderr
    else:
        assert r.returncode == 1
        assert "verify" in r.stderr or "status -22" in r.stderr, r.stderr
