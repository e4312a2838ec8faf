"""lcm-spy decodes the drl types: the jar of `make java` (lcm-gen -j, javac) read by lcm-spy's
own type lookup (lcm.spy.LCMTypeDatabase, by fingerprint) in tests/java/SpyDecode.java, on
logs of drl-train and drl-eval. Skipped unless `make java` built the jars."""
import re
import shutil

import pytest

from conftest import BIN, BUILD, run
from decrl import logs as drl_logs

LCM_JAR = "/usr/share/java/lcm.jar"
TYPES = BUILD / "lcmtypes" / "drl_types.jar"
DECODE = BUILD / "lcmtypes" / "spy_decode.jar"


@pytest.fixture(scope="module")
def java():
    exe = shutil.which("java")
    if not (exe and TYPES.exists() and DECODE.exists()):
        pytest.skip("no Java types: run `make java` (needs `make deps-java`)")
    return exe


def spy_decode(java, log):
    r = run([java, "-cp", f"{LCM_JAR}:{TYPES}:{DECODE}", "SpyDecode", log], timeout=120)
    return r


def test_spy_decodes_training_and_eval_logs(java, tmp_path):
    r = run([BIN / "drl-train", "--problem", "ballpush", "--scheme", "crl", "--runs", 2,
             "--episodes", 3, "--quiet", "--log", tmp_path / "t.lcmlog"])
    assert r.returncode == 0, r.stderr
    r = run([BIN / "drl-eval", "--problem", "ballpush", "--random", "drl", "--episodes", 2,
             "--quiet", "--log", tmp_path / "e.lcmlog"])
    assert r.returncode == 0, r.stderr
    t = spy_decode(java, tmp_path / "t.lcmlog")
    assert t.returncode == 0, t.stdout + t.stderr
    assert "Found 8 LCM types" in t.stdout  # one per lcmtypes/*.lcm
    assert "channel DRL_EPISODE drl.episode_t 6" in t.stdout
    assert "channel DRL_RUN drl.run_t 2" in t.stdout
    assert "undecoded 0" in t.stdout
    # The values Java decodes are the ones the Python types decode.
    drl = drl_logs.import_types()
    first = next(drl.episode_t.decode(d) for ch, _, d in drl_logs.events(str(tmp_path / "t.lcmlog"))
                 if ch == "DRL_EPISODE")
    fields = dict(re.findall(r"^field DRL_EPISODE (\S+) (.*)$", t.stdout, re.M))
    assert int(fields["utime"]) == first.utime
    assert int(fields["steps"]) == first.steps
    assert float(fields["global_return"]) == first.global_return
    assert fields["scheme"] == "crl"
    e = spy_decode(java, tmp_path / "e.lcmlog")
    assert e.returncode == 0 and "undecoded 0" in e.stdout
    assert "channel DRL_EVAL drl.episode_t 2" in e.stdout
    assert re.search(r"channel DRL_EVAL_STEP drl.eval_step_t \d+", e.stdout)


def test_a_foreign_message_is_reported_undecoded(java, tmp_path):
    import lcm
    log = lcm.EventLog(str(tmp_path / "x.lcmlog"), "w", overwrite=True)
    log.write_event(0, "OTHER", b"\x01\x02\x03\x04\x05\x06\x07\x08rest")
    log.close()
    r = spy_decode(java, tmp_path / "x.lcmlog")
    assert r.returncode == 1
    assert "channel OTHER NO TYPE 1" in r.stdout and "undecoded 1" in r.stdout
