"""Every Python tool ends an operating-system error with one line naming the file and a
non-zero exit, never a traceback, and leaves an existing output as it was."""
import subprocess
import sys

import pytest

from conftest import run, tool

PLOT, SWEEP = tool("drl-plot"), tool("drl-sweep")


def limited(cmd, kib):
    """cmd under a file-size limit of kib KiB (Python ignores SIGXFSZ: writes fail EFBIG)."""
    return subprocess.run(["bash", "-c", f'ulimit -f {kib}; exec "$@"', "limited",
                           *map(str, cmd)], capture_output=True, text=True)


def test_plot_under_a_size_limit_keeps_the_old_figure(small_logs, tmp_path):
    png = tmp_path / "fig.png"
    png.write_bytes(b"the old figure")
    r = limited([sys.executable, PLOT, *small_logs, "--png", png], 4)
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert r.stderr.startswith("drl-plot: ") and "too large" in r.stderr.lower()
    assert png.read_bytes() == b"the old figure"  # not cut, not replaced
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.png"]  # no temporary left


def test_plot_into_a_path_below_a_file(small_logs, tmp_path):
    (tmp_path / "f").write_text("x")
    r = run([sys.executable, PLOT, *small_logs, "--table", tmp_path / "f" / "t.md"])
    assert r.returncode != 0 and "Traceback" not in r.stderr, r.stderr
    assert "f" in r.stderr and "not a directory" in r.stderr


def test_sweep_spec_that_is_not_text(tmp_path):
    spec = tmp_path / "fig.png"
    spec.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe")
    r = run([sys.executable, SWEEP, "run", spec, "--out", tmp_path / "o"])
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert "not a text file" in r.stderr and "fig.png" in r.stderr


def test_sweep_out_that_is_a_file(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text('[sweep]\nproblem = "mcar3d"\nschemes = ["drl"]\nruns = 1\nepisodes = 2\n'
                    'seed = 1\n\n[grid]\nalpha = [0.1]\n')
    out = tmp_path / "taken"
    out.write_text("a user's file")
    r = run([sys.executable, SWEEP, "run", spec, "--out", out])
    assert r.returncode == 1 and "Traceback" not in r.stderr, r.stderr
    assert str(out) in r.stderr and out.read_text() == "a user's file"


def test_atomic_outputs_keep_the_usual_file_mode(tmp_path):
    """A file written whole through a temporary one gets the mode a plain write would give:
    the umask's for a new file, its own for one replaced (not mkstemp's 0600)."""
    import os
    from decrl import cli
    old = os.umask(0o022)
    try:
        new = tmp_path / "new.md"
        cli.write_text(new, "x")
        assert new.stat().st_mode & 0o777 == 0o644
        kept = tmp_path / "kept.sh"
        kept.write_text("old")
        kept.chmod(0o750)
        cli.write_text(kept, "new")
        assert kept.read_text() == "new" and kept.stat().st_mode & 0o777 == 0o750
    finally:
        os.umask(old)


# ---------------------------------------------------------------- C programs' input files

def _polgen(tmp_path):
    from conftest import BIN
    q = tmp_path / "p.qtab"
    r = run([BIN / "drl-polgen", "drl-ballpush", 5, q])
    assert r.returncode == 0, r.stderr
    return BIN, q


def test_export_names_why_its_input_cannot_be_read(tmp_path):
    """A missing input and a folder were both 'input/output error'."""
    BIN, _ = _polgen(tmp_path)
    (tmp_path / "d.qtab").mkdir()
    for args, why in [([tmp_path / "missing.qtab", tmp_path / "o.pol"], "No such file or directory"),
                      ([tmp_path / "d.qtab", tmp_path / "o.pol"], "Is a directory"),
                      (["--c-source", tmp_path / "o.c", tmp_path / "missing.pol"],
                       "No such file or directory")]:
        r = run([BIN / "drl-export", *args])
        assert r.returncode == 1, r.stderr
        assert "input/output error" not in r.stderr and why in r.stderr, r.stderr
        assert str(args[-1] if args[0] == "--c-source" else args[0]) in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.qtab", "p.qtab"]


def test_policy_loader_says_what_is_wrong_in_words(tmp_path):
    """drl-field (and drl-link) named a damaged policy by a status number ('status -5'), under
    drl-link's name even in drl-field."""
    BIN, q = _polgen(tmp_path)
    data = bytearray(q.read_bytes())
    cut = tmp_path / "cut.qtab"
    cut.write_bytes(data[:len(data) // 2])
    data[len(data) // 2] ^= 0x10
    flipped = tmp_path / "flipped.qtab"
    flipped.write_bytes(data)
    pol = tmp_path / "p.pol"
    assert run([BIN / "drl-export", "--grid", 2, q, pol]).returncode == 0
    pdata = bytearray(pol.read_bytes())
    pdata[len(pdata) // 2] ^= 0x01
    badpol = tmp_path / "bad.pol"
    badpol.write_bytes(pdata)
    for f, why in [(cut, "file truncated"), (flipped, "checksum mismatch"), (badpol, "CRC-32 mismatch")]:
        r = run([BIN / "drl-field", "--policy", f, "--trials", 1, "--quiet"])
        assert r.returncode == 1, r.stderr
        assert r.stderr.startswith(f"drl-field: {f}: bad ") and why in r.stderr, r.stderr
        assert "status -" not in r.stderr
    r = run([BIN / "drl-link", "--port", tmp_path / "none", "--mode", "host", "--lcm", "memq://",
             "--max-seconds", 0.1, "--policy", flipped])
    assert r.returncode != 0 and f"drl-link: {flipped}: bad .qtab file: checksum mismatch" in r.stderr


# ---------------------------------------------------------------- Python tools' input files

def test_a_folder_given_as_a_log_is_called_a_folder(tmp_path):
    d = tmp_path / "run.lcmlog"
    d.mkdir()
    r = run([sys.executable, tool("drl-logs"), "summary", d])
    assert r.returncode == 1 and "Traceback" not in r.stderr
    assert f"{d}: a folder, not an LCM log" in r.stderr, r.stderr


def test_logs_summary_of_a_log_without_a_whole_event(tmp_path):
    """The sync word and a few bytes: a summary of nothing was printed with exit 0."""
    log = tmp_path / "cut.lcmlog"
    log.write_bytes(b"\xed\xa1\xda\x01\x00\x00\x00")
    r = run([sys.executable, tool("drl-logs"), "summary", log])
    assert r.returncode == 1 and "Traceback" not in r.stderr, r.stderr
    assert "holds no whole event" in r.stderr and str(log) in r.stderr
    assert r.stdout == ""


def test_avr_profile_states_that_are_not_text(tmp_path):
    from conftest import BIN
    q, pol = tmp_path / "p.qtab", tmp_path / "p.pol"
    assert run([BIN / "drl-polgen", "drl-ballpush", 5, q]).returncode == 0
    assert run([BIN / "drl-export", "--grid", 2, q, pol]).returncode == 0
    png = tmp_path / "states.png"
    png.write_bytes(b"\x89PNG\r\n\x1a\n\xff\xfe\x00")
    r = run([sys.executable, tool("drl-avr-profile"), "-n", 3, pol, png])
    assert r.returncode == 1 and "Traceback" not in r.stderr, r.stderr
    assert f"{png}: not a text file" in r.stderr
    r = run([sys.executable, tool("drl-avr-profile"), "-n", 3, pol, tmp_path])
    assert r.returncode == 1 and f"{tmp_path}: Is a directory" in r.stderr, r.stderr
    assert "[Errno" not in r.stderr


@pytest.mark.parametrize("sub", ["run", "hillclimb", "optimize", "final"])
@pytest.mark.parametrize("content, why", [(b"\x89PNG\r\n\x1a\n\xff\xfe", "not a text file"),
                                          (b"[sweep\nproblem=", "not valid TOML")])
@pytest.mark.parametrize("how", ["script", "module"])
def test_every_sweep_command_refuses_a_spec_it_cannot_read(sub, content, why, how, tmp_path):
    """optimize and final read the spec themselves: a binary file was a UnicodeDecodeError
    traceback; run as `python -m decrl.tools.sweep` their SpecError escaped main (another copy
    of the class); and the file was named twice."""
    spec = tmp_path / "spec.toml"
    spec.write_bytes(content)
    cmd = [sys.executable, SWEEP] if how == "script" else [sys.executable, "-m", "decrl.tools.sweep"]
    r = run([*cmd, sub, spec, "--out", tmp_path / "o"])
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert r.stderr.strip() == f"drl-sweep: {spec}: " + r.stderr.strip().split(": ", 2)[2]
    assert why in r.stderr and r.stderr.count(str(spec)) == 1, r.stderr


def test_export_says_why_an_output_cannot_be_written(tmp_path):
    """--c-source of a .pol that cannot be written ended with exit 1 and no word."""
    BIN, q = _polgen(tmp_path)
    pol = tmp_path / "p.pol"
    assert run([BIN / "drl-export", "--grid", 2, q, pol]).returncode == 0
    d = tmp_path / "d.c"
    d.mkdir()
    for args in (["--c-source", d, pol], ["--grid", 2, "--c-source", d, q, tmp_path / "o.pol"],
                 ["--grid", 2, q, d]):
        r = run([BIN / "drl-export", *args])
        assert r.returncode == 1, r.stderr
        assert f"drl-export: cannot write {d}: Is a directory" in r.stderr, r.stderr


def test_a_figure_name_that_is_no_format_is_a_usage_error(small_logs, tmp_path):
    """--png fig.txt was matplotlib's ValueError traceback after all the work."""
    r = run([sys.executable, PLOT, *small_logs, "--png", tmp_path / "fig.txt"])
    assert r.returncode == 2 and "Traceback" not in r.stderr, r.stderr
    assert f"{tmp_path / 'fig.txt'}: '.txt' is not a figure format" in r.stderr
    assert ".png" in r.stderr and list(tmp_path.iterdir()) == []


def test_a_failed_atomic_write_names_the_file_asked_for(small_logs, tmp_path):
    """Past a size limit the error named no file ('File too large'); the file asked for is
    named, not the temporary one."""
    table = tmp_path / "t.md"
    r = limited([sys.executable, PLOT, *small_logs, "--png", tmp_path / "fig.png",
                 "--table", table], 4)
    assert r.returncode == 1, r.stderr
    assert r.stderr.startswith(f"drl-plot: {tmp_path / 'fig.png'}: "), r.stderr
    assert ".tmp" not in r.stderr
    from decrl import cli
    ro = tmp_path / "missing-folder" / "x.md"
    with pytest.raises(FileNotFoundError) as e:
        cli.write_text(ro, "x")
    assert e.value.filename == str(ro)


@pytest.fixture(scope="module")
def ballpush_eval_log(tmp_path_factory):
    from conftest import BIN
    d = tmp_path_factory.mktemp("bpeval")
    assert run([BIN / "drl-polgen", "drl-ballpush", 2, d / "p.qtab"]).returncode == 0
    r = run([BIN / "drl-eval", "--problem", "ballpush", "--episodes", 2, "--quiet", "--log",
             d / "e.lcmlog", d / "p.qtab"])
    assert r.returncode == 0, r.stderr
    return d / "e.lcmlog"


def test_trajectories_figure_is_written_whole(ballpush_eval_log, tmp_path):
    """drl-trajectories saved with matplotlib directly: past a size limit the old figure was
    cut; a name with no figure format was a traceback."""
    png = tmp_path / "t.png"
    png.write_bytes(b"the old figure")
    r = limited([sys.executable, tool("drl-trajectories"), "--png", png, ballpush_eval_log], 4)
    assert r.returncode == 1 and "Traceback" not in r.stderr, r.stderr
    assert f"{png}: " in r.stderr and "too large" in r.stderr.lower()
    assert png.read_bytes() == b"the old figure"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.png"]
    r = run([sys.executable, tool("drl-trajectories"), "--png", tmp_path / "t.qtab",
             ballpush_eval_log])
    assert r.returncode == 2 and "'.qtab' is not a figure format" in r.stderr, r.stderr


@pytest.mark.parametrize("value, ok", [("", False), ("0.0001", False), ("1e7", False),
                                       (" 5", False), ("0.001", True), ("100000", True)])
def test_sweep_checks_the_progress_period_as_drl_train_does(value, ok, tmp_path):
    """drl-sweep took '' and 0.0001 (then every drl-train it started refused them, reported as
    an error of sweep.schemes) and refused 1e5, which drl-train takes."""
    import os
    from decrl.tools import sweep
    from conftest import BIN
    old = os.environ.get("DRL_PROGRESS_S")
    os.environ["DRL_PROGRESS_S"] = value
    try:
        if ok:
            assert sweep.progress_interval() == float(value)
        else:
            with pytest.raises(RuntimeError, match="DRL_PROGRESS_S="):
                sweep.progress_interval()
        r = run([BIN / "drl-train", "--problem", "mcar3d", "--scheme", "drl", "--runs", 1,
                 "--episodes", 1, "--log", tmp_path / "l.lcmlog"])  # the C programs' verdict
        assert (r.returncode == 0) == ok, r.stderr
    finally:
        if old is None:
            del os.environ["DRL_PROGRESS_S"]
        else:
            os.environ["DRL_PROGRESS_S"] = old


def test_outputs_that_are_an_input_are_refused(small_logs, ballpush_eval_log, tmp_path):
    """drl-plot --table, drl-logs export --csv, drl-states -o and drl-trajectories --png
    replaced the very log they read (its data gone, exit 0)."""
    from conftest import BIN
    exp = tmp_path / "exp"
    r = run([BIN / "drl-train", "--problem", "mcar3d", "--scheme", "drl", "--runs", 1,
             "--episodes", 2, "--quiet", "--out", exp])
    assert r.returncode == 0, r.stderr
    log = tmp_path / "t.lcmlog"
    log.write_bytes(small_logs[0].read_bytes())
    ev = tmp_path / "e.lcmlog"
    ev.write_bytes(ballpush_eval_log.read_bytes())
    kept = {p: p.read_bytes() for p in (log, ev, exp / "train.lcmlog")}
    for cmd, opt, out in [
            ([tool("drl-plot"), exp, "--table"], "--table", exp / "train.lcmlog"),
            ([tool("drl-plot"), log, "--png"], "--png", log),
            ([tool("drl-logs"), "export", log, "--csv"], "--csv", tmp_path / "." / "t.lcmlog"),
            ([tool("drl-states"), ev, "-o"], "--out", ev),
            ([tool("drl-trajectories"), ev, "--png"], "--png", ev)]:
        r = run([sys.executable, *cmd, out])
        assert r.returncode == 2 and "Traceback" not in r.stderr, (cmd, r.stderr)
        assert f"{opt} {out} is the input" in r.stderr, r.stderr
    for p, data in kept.items():
        assert p.read_bytes() == data


def test_polgen_says_why_it_cannot_write(tmp_path):
    """A write that failed was 'input/output error' whatever the cause."""
    from conftest import BIN
    r = run([BIN / "drl-polgen", "tiny", 1, tmp_path])
    assert r.returncode == 1 and f"drl-polgen: {tmp_path}: Is a directory" in r.stderr, r.stderr
    out = tmp_path / "big.qtab"
    r = limited([BIN / "drl-polgen", "mcar-drl", 1, out], 1)
    assert r.returncode == 1 and f"drl-polgen: {out}: File too large" in r.stderr, r.stderr
    assert list(tmp_path.iterdir()) == []


def test_logs_export_names_the_file_it_cannot_write(small_logs, tmp_path):
    """drl-logs export printed Python's '[Errno 28] No space left on device' with no file,
    'File exists' for a path below a file, and replaced the log given as --runs-out."""
    logs = tool("drl-logs")
    out = tmp_path / "e.csv"
    r = limited([sys.executable, logs, "export", small_logs[0], "--csv", out], 4)
    assert r.returncode == 1 and "[Errno" not in r.stderr, r.stderr
    assert r.stderr.startswith(f"drl-logs: {out}: File too large"), r.stderr
    (tmp_path / "f").write_text("x")
    r = run([sys.executable, logs, "export", small_logs[0], "--csv", tmp_path / "f" / "e.csv"])
    assert r.returncode == 1 and f"{tmp_path / 'f'} exists and is not a directory" in r.stderr
    log = tmp_path / "t.lcmlog"
    log.write_bytes(small_logs[0].read_bytes())
    r = run([sys.executable, logs, "export", log, "--csv", out, "--runs-out", log])
    assert r.returncode == 2 and f"--runs-out {log} is the input" in r.stderr, r.stderr
    assert log.read_bytes() == small_logs[0].read_bytes()


def test_eval_log_is_replaced_only_when_whole(tmp_path):
    """drl-eval --log over an existing log: past a size limit (a full disk) or on SIGINT the
    old log was already cut to nothing; now it stays as it was, with no temporary file."""
    import signal
    import time
    from conftest import BIN
    q = tmp_path / "p.qtab"
    assert run([BIN / "drl-polgen", "mcar-drl", 4, q]).returncode == 0
    log = tmp_path / "e.lcmlog"
    log.write_bytes(b"the old log")
    cmd = [BIN / "drl-eval", "--problem", "mcar3d", "--episodes", 20, "--quiet", "--log", log, q]
    r = limited(cmd, 16)
    assert r.returncode == 1 and f"writing {log} failed: File too large" in r.stderr, r.stderr
    assert log.read_bytes() == b"the old log"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["e.lcmlog", "p.qtab"]
    p = subprocess.Popen([str(c) for c in cmd[:4]] + ["100000", *map(str, cmd[5:])],
                         stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    p.wait(20)
    assert p.returncode == -signal.SIGINT
    assert log.read_bytes() == b"the old log"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["e.lcmlog", "p.qtab"]
    r = run(cmd)
    assert r.returncode == 0, r.stderr
    assert log.read_bytes()[:4] == b"\xed\xa1\xda\x01"  # an LCM log now
    assert sorted(p.name for p in tmp_path.iterdir()) == ["e.lcmlog", "p.qtab"]


def test_eval_summary_that_cannot_be_written_keeps_an_old_log(tmp_path):
    """A --summary that cannot be written fails the evaluation: its --log is not put in
    place either (an existing one stays), and nothing is left behind."""
    from conftest import BIN
    q = tmp_path / "p.qtab"
    assert run([BIN / "drl-polgen", "mcar-drl", 4, q]).returncode == 0
    log = tmp_path / "e.lcmlog"
    log.write_bytes(b"the old log")
    (tmp_path / "s.txt").mkdir()
    r = run([BIN / "drl-eval", "--problem", "mcar3d", "--episodes", 2, "--quiet", "--log", log,
             "--summary", tmp_path / "s.txt", q])
    assert r.returncode == 1 and f"cannot write {tmp_path / 's.txt'}" in r.stderr, r.stderr
    assert log.read_bytes() == b"the old log"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["e.lcmlog", "p.qtab", "s.txt"]


def test_train_manifest_of_policies_beside_it(tmp_path):
    """--policy-dir the manifest's own folder: the manifest said policy_dir "x" (and wrote
    before its buffer: UBSan 'index 18446744073709551615 out of bounds')."""
    import json
    from conftest import BIN
    r = run([BIN / "drl-train", "--problem", "mcar3d", "--scheme", "drl", "--runs", 1,
             "--episodes", 2, "--quiet", "--log", tmp_path / "t.lcmlog", "--policy-dir", tmp_path])
    assert r.returncode == 0 and "runtime error" not in r.stderr, r.stderr
    man = json.loads((tmp_path / "t.manifest.json").read_text())
    assert man["policy_dir"] == "."
    assert (tmp_path / man["policy_dir"] / "drl-run00.qtab").exists()


def test_train_manifest_that_cannot_be_written_frees_what_it_opened(tmp_path):
    """Under ASan (DRL_BUILD=build-asan) LeakSanitizer reported the log and the manifest left
    open when the manifest could not be written; in any build it is an error naming it."""
    from conftest import BIN
    man = tmp_path / "t.manifest.json"
    man.mkdir()  # the manifest's path is taken by a folder
    r = run([BIN / "drl-train", "--problem", "mcar3d", "--scheme", "drl", "--runs", 1,
             "--episodes", 2, "--quiet", "--log", tmp_path / "t.lcmlog"])
    assert r.returncode == 1, r.stderr
    assert f"cannot write manifest {man}" in r.stderr and "Sanitizer" not in r.stderr, r.stderr


def test_train_stopped_by_a_write_error_keeps_its_runs_and_resumes(tmp_path):
    """A log write that fails mid-training (here a file-size limit: EFBIG) stops drl-train with
    exit 1, the runs written before it kept and the manifest marked "interrupted" with the way
    on; --resume then finishes it, and its records equal an uninterrupted training's."""
    import json
    from conftest import BIN
    from decrl import logs
    args = ["--problem", "mcar3d", "--scheme", "drl", "--runs", 8, "--episodes", 60,
            "--jobs", 1, "--quiet"]
    out = tmp_path / "exp"
    r = limited([BIN / "drl-train", *args, "--out", out], 24)
    assert r.returncode == 1, r.stderr
    assert "writing" in r.stderr and "train.lcmlog failed" in r.stderr
    assert f"drl-train --resume {out} finishes the experiment" in r.stderr
    m = json.loads((out / "manifest.json").read_text())
    assert m["status"] == "interrupted"
    kept = int(r.stderr.split("stopped: ")[1].split(" of ")[0])
    assert 0 < kept < 8
    r = run([BIN / "drl-train", "--resume", out, "--quiet"])
    assert r.returncode == 0, r.stderr
    whole = tmp_path / "whole"
    r = run([BIN / "drl-train", *args, "--out", whole])
    assert r.returncode == 0, r.stderr
    a = logs.load([str(out)])[("mcar3d", "drl")]
    b = logs.load([str(whole)])[("mcar3d", "drl")]
    assert (a.paper_index == b.paper_index).all() and (a.global_return == b.global_return).all()
