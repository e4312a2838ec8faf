"""Command-line conventions of the robot-side programs, and the defects they used to have:
--help/-h to stdout with exit 0 and no files; an unknown option gives the usage on stderr and
exit 2; numbers are parsed strictly and range-checked, and the message names the option;
drl-flash checks a policy on the host before it opens the port, and refuses a policy of
another problem than the robot's, showing both signatures."""
import os
import re
import struct
import subprocess
import time
import zlib

import pytest

from conftest import BIN, run, stop_process

PROGRAMS = ["drl-flash", "drl-link", "drl-link-bench", "drl-avrsim", "drl-robot-emu",
            "drl-export", "drl-polgen", "drl-avrprof"]


def exe(name):
    p = BIN / name
    if not p.exists():
        pytest.fail(f"{p} missing: build first (make)")
    return p


@pytest.mark.parametrize("prog", PROGRAMS)
@pytest.mark.parametrize("flag", ["--help", "-h"])
def test_help_to_stdout_no_work(prog, flag, tmp_path):
    r = run([exe(prog), flag], cwd=tmp_path, timeout=10)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("usage: " + prog), r.stdout
    assert r.stderr == ""
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("prog", PROGRAMS)
def test_unknown_option_usage_on_stderr(prog, tmp_path):
    r = run([exe(prog), "--no-such-option"], cwd=tmp_path, timeout=10)
    assert r.returncode == 2
    assert "usage: " + prog in r.stderr and r.stdout == ""
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def policies(tmp_path_factory):
    d = tmp_path_factory.mktemp("pol")
    out = {}
    for shape, seed in (("drl-ballpush", 4), ("drl-ballpush", 5), ("tiny", 1), ("mcar-drl", 2)):
        q = d / f"{shape}-{seed}.qtab"
        p = d / f"{shape}-{seed}.pol"
        assert run([exe("drl-polgen"), shape, seed, q]).returncode == 0
        r = run([exe("drl-export"), q, p])
        assert r.returncode == 0, r.stderr
        out[(shape, seed)] = (q, p, r.stdout)
    return out


# (argv after the program, expected part of stderr, exit status)
EXPORT_BAD = [
    (["--grid", "100000"], '--grid 100000: out of range; wants an integer in 1..1000', 2),
    (["--grid", "0"], '--grid 0: out of range; wants an integer in 1..1000', 2),
    (["--gmin", "nan"], '--gmin nan: not a number', 2),
    (["--gmin", "abc"], '--gmin abc: not a number', 2),
    (["--gmin", "1"], '--gmin 1: out of range', 2),
    (["--random", "-5"], '--random -5: out of range; wants an integer in 0..100000000', 2),
    (["--min-agree", "nan"], '--min-agree nan: not a number; wants a number in [0, 100]', 2),
    (["--drive", "nonesense"], '--drive "nonesense" is not', 2),
]


@pytest.mark.parametrize("args,msg,code", EXPORT_BAD)
def test_export_bad_values(policies, tmp_path, args, msg, code):
    q = policies[("drl-ballpush", 4)][0]
    r = run([exe("drl-export")] + args + [q, tmp_path / "o.pol"])
    assert r.returncode == code and msg in r.stderr, r.stderr
    assert not (tmp_path / "o.pol").exists()


def test_export_grid_too_many_states(policies, tmp_path):
    # 100 points in each of 4 dimensions: 10^8 states, over the limit, refused (it used to wrap
    # around and report "grid: 0 states")
    q = policies[("drl-ballpush", 4)][0]
    r = run([exe("drl-export"), "--grid", "100", q, tmp_path / "o.pol"])
    assert r.returncode == 2 and "100^4 states" in r.stderr, r.stderr


def test_export_states_directory(policies, tmp_path):
    q = policies[("drl-ballpush", 4)][0]
    r = run([exe("drl-export"), "--states", tmp_path, q, tmp_path / "o.pol"])
    assert r.returncode == 2 and "--states" in r.stderr and "not a readable file" in r.stderr


def test_export_says_when_a_policy_does_not_fit_a_slot(policies):
    fits = policies[("drl-ballpush", 4)][2]
    assert "robot slot: fits, 15404 of 22272 bytes" in fits
    big = policies[("mcar-drl", 2)]
    size = os.path.getsize(big[1])
    assert f"robot slot: does not fit: {size} bytes of policy, a robot slot takes 22272" in big[2]


def test_polgen_bad_arguments(tmp_path):
    r = run([exe("drl-polgen"), "tinyy", "1", tmp_path / "x.qtab"])
    assert r.returncode == 2 and 'SHAPE tinyy: not one of' in r.stderr
    r = run([exe("drl-polgen"), "tiny", "1x", tmp_path / "x.qtab"])
    assert r.returncode == 2 and 'SEED 1x: not an integer' in r.stderr
    assert list(tmp_path.iterdir()) == []


FLASH_BAD = [
    (["--port", "/dev/null", "--mode", "gredy"], '--mode gredy: not one of: direct, greedy', 2),
    (["--port", "/dev/null", "--timeout", "abc", "--info"], '--timeout abc: not an integer', 2),
    (["--port", "/dev/null", "--timeout", "-1", "--info"], '--timeout -1: out of range', 2),
    (["--port", "/dev/null", "--info"], "not a serial device or pseudo-terminal", 1),
]


@pytest.mark.parametrize("args,msg,code", FLASH_BAD)
def test_flash_bad_values(args, msg, code):
    r = run([exe("drl-flash")] + args, timeout=10)
    assert r.returncode == code and msg in r.stderr, r.stderr


def damaged(src, dst, how):
    b = bytearray(src.read_bytes())
    if how == "crc":
        b[len(b) // 2] ^= 0x04
    elif how == "version":
        b[4] = 9
        b[-4:] = struct.pack("<I", zlib.crc32(bytes(b[:-4])))
    elif how == "kind":  # a dense (version 2) file claiming the compact kind
        b[55] = 1
        b[-4:] = struct.pack("<I", zlib.crc32(bytes(b[:-4])))
    elif how == "size":
        b = b[:-8]
    elif how == "magic":
        b[0:4] = b"XPOL"
    elif how == "scheme":  # a DRL policy relabelled CRL, its CRC made right again
        b[28:44] = b"crl15".ljust(16, b"\0")
        b[-4:] = struct.pack("<I", zlib.crc32(bytes(b[:-4])))
    dst.write_bytes(bytes(b))
    return dst


@pytest.mark.parametrize("how,msg", [("crc", "CRC: CRC-32 mismatch"),
                                     ("version", "version: format version 9"),
                                     ("kind", "format: feature kind 1 with format version 2"),
                                     ("size", "size: the header says"),
                                     ("magic", "format: not a .pol file"),
                                     ("scheme", 'scheme: the scheme name "crl15" says '
                                                "centralised (one agent over the joint actions), "
                                                "the file has 2 agents")])
def test_flash_checks_the_file_before_the_port(policies, tmp_path, how, msg):
    bad = damaged(policies[("drl-ballpush", 4)][1], tmp_path / "bad.pol", how)
    # the port does not exist: a message about the file, not the port, proves the order
    r = run([exe("drl-flash"), "--port", tmp_path / "no-such-port", bad], timeout=10)
    assert r.returncode == 1 and "refused before upload: " + msg in r.stderr, r.stderr
    assert "no-such-port" not in r.stderr
    r = run([exe("drl-flash"), "--check", policies[("drl-ballpush", 4)][1]])
    assert r.returncode == 0 and "valid, 15404 bytes" in r.stdout


def test_flash_refuses_a_policy_too_big_for_a_slot(policies, tmp_path):
    r = run([exe("drl-flash"), "--port", tmp_path / "no-such-port", policies[("mcar-drl", 2)][1]])
    assert r.returncode == 1 and "a robot slot takes 22272 bytes of policy" in r.stderr


@pytest.fixture
def emu(tmp_path):
    p = subprocess.Popen([str(exe("drl-robot-emu")), "--quiet", "--flash", str(tmp_path / "f.bin")],
                         stdout=subprocess.PIPE, text=True)
    try:
        pty = p.stdout.readline().split()[1]
        yield pty
    finally:
        stop_process(p)


def info(pty):
    r = run([exe("drl-flash"), "--port", pty, "--info"], timeout=30)
    assert r.returncode == 0, r.stderr
    return r.stdout


def test_flash_wrong_problem_refused_with_both_signatures(policies, emu):
    a, b, tiny = (policies[k][1] for k in (("drl-ballpush", 4), ("drl-ballpush", 5), ("tiny", 1)))
    assert run([exe("drl-flash"), "--quiet", "--port", emu, a], timeout=60).returncode == 0
    crc_a = "%08x" % struct.unpack("<I", a.read_bytes()[-4:])[0]
    r = run([exe("drl-flash"), "--quiet", "--port", emu, tiny], timeout=60)
    assert r.returncode == 1 and "is for another problem or scheme than the robot's" in r.stderr
    file_line = re.search(r"^  file: +(.*)$", r.stderr, re.M).group(1)
    robot_line = re.search(r"^  robot: +(.*)$", r.stderr, re.M).group(1)
    assert file_line.startswith("tiny/") and "2 dims" in file_line
    assert robot_line.startswith("ballpush/drl") and "4 dims, 625 features" in robot_line
    assert "7+3 actions" in robot_line
    assert f"crc {crc_a}" in info(emu)  # the working policy stays
    # same problem, other weights: no question asked
    r = run([exe("drl-flash"), "--quiet", "--port", emu, b], timeout=60)
    assert r.returncode == 0 and "uploaded and verified" in r.stdout, r.stderr
    r = run([exe("drl-flash"), "--quiet", "--port", emu, "--replace-problem", tiny], timeout=60)
    assert r.returncode == 0 and "uploaded and verified" in r.stdout, r.stderr
    assert "tiny/" in info(emu)


def test_flash_robot_reply_codes_keep_their_meaning(policies, emu):
    a = policies[("drl-ballpush", 4)][1]
    r = run([exe("drl-flash"), "--quiet", "--port", emu, "--corrupt-at", "5000", a], timeout=60)
    assert r.returncode == 1
    assert "refused by the robot at commit: status -24" in r.stderr, r.stderr
    assert "damaged on the way" in r.stderr
    assert "policy: none" in info(emu)


AVRSIM_BAD = [
    (["--max-seconds", "nan", "x.elf"], '--max-seconds nan: not a number', 2),
    (["--max-seconds", "-1", "x.elf"], '--max-seconds -1: out of range', 2),
    (["/bin/ls"], "an ELF file for another machine than the AVR", 1),
    (["NOTELF"], "not an ELF file", 1),
    ([], "give exactly one FIRMWARE.elf", 2),
]


@pytest.mark.parametrize("args,msg,code", AVRSIM_BAD)
@pytest.mark.parametrize("prog", ["drl-avrsim", "drl-avrprof"])
def test_avrsim_bad_input(tmp_path, prog, args, msg, code):
    (tmp_path / "NOTELF").write_text("not a program\n")
    if prog == "drl-avrprof":
        if args and args[0] == "--max-seconds":
            args = ["--max-cycles"] + args[1:]
            msg = msg.replace("--max-seconds", "--max-cycles")
        if args:
            args = args + ["out.tsv"]
        else:
            msg = "usage: drl-avrprof"
    r = run([exe(prog)] + args, cwd=tmp_path, timeout=10)
    assert r.returncode == code and msg in r.stderr, r.stderr
    assert not (tmp_path / "out.tsv").exists()


def test_avrprof_never_writes_over_its_program_or_a_folder(tmp_path):
    """OUT.tsv naming the ELF itself (by another spelling) or a folder is refused before the
    run, and the ELF is left as it was; a profile is written whole."""
    elf = BIN.parent / "firmware" / "atmega128-sim" / "drl-fw.elf"
    if not elf.exists():
        pytest.skip("no simavr firmware image in this build")
    mine = tmp_path / "w.elf"
    mine.write_bytes(elf.read_bytes())
    r = run([exe("drl-avrprof"), "--max-cycles", "1000", mine, f"{tmp_path}/./w.elf"], timeout=30)
    assert r.returncode == 2 and "is the program" in r.stderr, r.stderr
    assert mine.read_bytes() == elf.read_bytes()
    r = run([exe("drl-avrprof"), "--max-cycles", "1000", mine, tmp_path], timeout=30)
    assert r.returncode == 2 and "is a folder" in r.stderr, r.stderr
    out = tmp_path / "p.tsv"
    r = run([exe("drl-avrprof"), "--max-cycles", "1000", mine, out], timeout=30)
    rows = [l.split("\t") for l in out.read_text().splitlines()]
    profiled = int(re.search(r"profiled (\d+)", r.stdout).group(1))
    assert rows and sum(int(c) for _, c in rows) == profiled >= 1000  # the whole profile


def test_robot_emu_says_why_a_flash_file_is_refused(tmp_path):
    (tmp_path / "x.png").write_bytes(b"\x89PNG" + bytes(45))
    r = run([exe("drl-robot-emu"), "--flash", tmp_path / "x.png"], timeout=10)
    assert r.returncode == 1 and "is 49 bytes, not a flash file" in r.stderr, r.stderr
    r = run([exe("drl-robot-emu"), "--flash", tmp_path], timeout=10)
    assert r.returncode == 1 and "is a folder" in r.stderr, r.stderr


LINK_BAD = [
    (["--port", "/tmp/x", "--field-margin", "nan"], '--field-margin nan: not a number; wants a number in [0, 10]', 2),
    (["--port", "/tmp/x", "--field-margin", "-5"], '--field-margin -5: out of range; wants a number in [0, 10]', 2),
    (["--port", "/tmp/x", "--max-frame-age", "abc"], '--max-frame-age abc: not a number', 2),
    (["--port", "/tmp/x", "--stale", "0"], '--stale 0: out of range', 2),
    (["--port", "/dev/null", "--lcm", "memq://"], "--port /dev/null: not a serial device", 2),
]


@pytest.mark.parametrize("args,msg,code", LINK_BAD)
def test_link_bad_values(args, msg, code):
    r = run([exe("drl-link")] + args + ["--max-seconds", "1"], timeout=10)
    assert r.returncode == code and msg in r.stderr, r.stderr


def test_link_bench_bad_values():
    r = run([exe("drl-link-bench"), "--bin", BIN, "--frames", "abc"], timeout=10)
    assert r.returncode == 2 and '--frames abc: not an integer; wants an integer in 10..1000000' in r.stderr
    r = run([exe("drl-link-bench"), "--bin", BIN, "--rate", "nan"], timeout=10)
    assert r.returncode == 2 and '--rate nan: not a number' in r.stderr
    r = run([exe("drl-link-bench"), "--bin", BIN, "--flood", "100"], timeout=10)
    assert r.returncode == 2 and "--robot with --flood" in r.stderr
    r = run([exe("drl-link-bench"), "--bin", BIN, "--stale-trials", "0"], timeout=10)
    assert r.returncode == 2 and "--stale-trials 0" in r.stderr
