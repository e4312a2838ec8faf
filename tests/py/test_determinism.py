"""Results pinned bit for bit: small fixed trainings, an evaluation and exported policies.

Refactoring must not change what the programs compute. This test runs a few short, fixed
trainings (3-D mountain car DRL / CRL-5a / CRL-9a, ball-pushing DRL / CRL), a greedy
evaluation and drl-export, and compares SHA-256 hashes of what they wrote against hashes pinned
below. The hashes are computed here, independently of the programs: the policy files (.qtab,
.pol) are hashed as bytes; the LCM records are decoded with the Python LCM bindings and every
field that is a result (not the timestamp, not the wall time) is hashed in a fixed text form,
floats by their exact IEEE-754 bits. The timestamps are left out on purpose, so that a change
of how records are stamped does not count as a change of results.

The pins hold for this toolchain (Debian 12: glibc's libm, Box2D 2.4.1) and for every build
type of this tree (Release with -march=native, the sanitizer build, DRL_NATIVE=OFF): the
learners keep a fixed order of floating-point operations whatever the instruction set.

When a change is meant to change results (a new learning rule, a fixed bug), run this test,
check that the new numbers are right by other means, and replace the pins with the values the
failure message prints, saying why in the commit.
"""
import hashlib
import struct

import pytest

from conftest import BIN, run
from decrl import logs as drl_logs

# Pinned on main at the commit that made the paper preset's double trace step the authors'
# Table 2 order (both trace steps before the weight step).
PINS = {
    "mcar3d-drl episodes": "c09264efd887e2ea1ce938543939fbb9587fbe13718e2aa3c5ccd834d592c12e",
    "mcar3d-drl runs": "a6461ef9179942efb3b2e6f610f69a9c5a42243ffed978d2c87fd1b5223ba4ad",
    "mcar3d-drl policies": "1343dfdcdd699668cc3ff98625f670fa23e278b1374ff235a9989f205b8d7f72",
    "mcar3d-crl5 episodes": "a281473442b16de86f52fb3eafc28ea9e25f165f1e00065427a5c52380a57cd0",
    "mcar3d-crl5 runs": "c7e7ac480cb66c9392f0073bf27ea727c4d682a8a7365ff8e44ef6b905805d1a",
    "mcar3d-crl5 policies": "4135439dd22fbed682ca6b589d23d125f424fecabce2c4d6f1d59f39503014ad",
    "mcar3d-crl9 episodes": "c8879179fbb1420693f4b4ff13e9aa78d70ba9966348e89b12186e893bb41505",
    "mcar3d-crl9 runs": "0f8e469703d1d5f3acdb01796cd827218abcfce19e4449a798caa30d538b5e3e",
    "mcar3d-crl9 policies": "1263aad162549961c601b7b796f68a7f2d3d2a4b78af612cdb220d4c2c04b938",
    "ballpush-drl episodes": "07a7241384709bb64bfd4ce8cb0db57c7ff9f1ea2c9e2777621de613a3c3215d",
    "ballpush-drl runs": "e906d09fafd94a1c94453b936950e720a47eab556a8709b858003e40f3fd6f99",
    "ballpush-drl policies": "4467e54e499c4c3816dbd41422b8db4509ae3f8411e74dd649e98d0bde3d684f",
    "ballpush-crl episodes": "c0495073b636d02f38518306682a36c23014254724810a480d420f9c4d0bb441",
    "ballpush-crl runs": "aca6822766655a0c6ef04514ea99b3eb8eac57101e1096be3e06f5074880a4c9",
    "ballpush-crl policies": "c02edbbf33a6a3b7005aa3f24c536f1d1bef74419e0771e8ce46fa04fca932e7",
    # Dribbling and a coordination scheme, pinned with the build from before sim/world2d (the
    # Box2D world ballpush and dribbling share) and unchanged by it.
    "dribbling-drl-lenient episodes": "7f240f761bc80136de0f1a0357fe3e868d48ab9d0e8344e83ea018fa735f2670",
    "dribbling-drl-lenient runs": "77d48f01ee94b2511a76eea88ca49f3c9743501fb8948386859fc622df502ace",
    "dribbling-drl-lenient policies": "04ad681abf23abe6be60705ff844759c363982971cf31cf79c728aa83e3dfe84",
    # drl-eval seeds every episode from (seed, episode) since the experiment-folder change, so
    # every policy meets the same start poses: the evaluation pins were taken anew then.
    "ballpush-drl eval episodes": "6b80e9f8718413b6885bd719e28a02484db95dcd1d169a706c454aa58a2d3ef8",
    "ballpush-drl eval steps": "e6092734abf4f007f04366707525f3c002188d39af7d278133ea8698ccf06bcf",
    "ballpush-drl export pol": "d597263bae00ae78f0ecfd4eb1cf2e8308fffeba36c993ed7700342ad3330bb4",
    # drl-polgen takes its grid from drl-train's ball-pushing preset since the layering change
    # (gamma and phi cores at -45, -15, 0, 15, 45 deg, not evenly spaced): pinned anew then,
    # after checking that its .pol header equals a trained policy's but for the weight scale.
    "polgen drl-ballpush qtab": "8138728f5ebbd8dcc6715929bfe59b917a7083869abb55f20239c23be81cb669",
    "polgen drl-ballpush pol": "152b88670be252f4c6c8d1e47d301d954f705c0b66ffebab66cae3c339c5e1d6",
}

TRAININGS = [  # problem, scheme, runs, episodes
    ("mcar3d", "drl", 2, 4),
    ("mcar3d", "crl5", 2, 4),
    ("mcar3d", "crl9", 2, 4),
    ("ballpush", "drl", 2, 20),
    ("ballpush", "crl", 2, 20),
    ("dribbling", "drl-lenient", 2, 10),
]


def f64(x):
    return struct.pack("<d", x).hex()


def episode_line(m):
    return " ".join([m.problem, m.scheme, str(m.run), str(m.episode), str(m.steps),
                     f64(m.global_return), str(m.nagents),
                     *[f64(v) for v in m.agent_return], f64(m.paper_index), str(int(m.goal)),
                     f64(m.explore), str(int(m.gave_up))])


def run_line(m):
    return " ".join([m.problem, m.scheme, m.preset, str(m.run), str(m.runs), str(m.episodes),
                     str(m.seed), str(m.q_cells), str(m.env_steps), f64(m.final_performance)])


def step_line(m):
    return " ".join([m.problem, m.scheme, str(m.policy), str(m.episode), str(m.step),
                     *[f64(v) for v in m.robot], *[f64(v) for v in m.ball],
                     *[f64(v) for v in m.state], *[f64(v) for v in m.cmd], f64(m.reward),
                     str(int(m.terminal)), str(int(m.goal))])


def log_lines(path, channel, decode, line):
    out = [line(decode(data)) for _, _, data in drl_logs.events(str(path), {channel})]
    assert out, f"{path}: no {channel} records"
    return out


def digest_lines(lines):
    return hashlib.sha256("".join(x + "\n" for x in lines).encode()).hexdigest()


def digest_files(paths):
    h = hashlib.sha256()
    for p in paths:
        h.update(p.name.encode() + b"\0" + hashlib.sha256(p.read_bytes()).digest())
    return h.hexdigest()


@pytest.fixture(scope="module")
def digests(tmp_path_factory):
    drl = drl_logs.import_types()
    w = tmp_path_factory.mktemp("determinism")
    got = {}
    for problem, scheme, runs, episodes in TRAININGS:
        key = f"{problem}-{scheme}"
        log, pol = w / f"{key}.lcmlog", w / f"{key}-policies"
        r = run([BIN / "drl-train", "--problem", problem, "--scheme", scheme, "--runs", runs,
                 "--episodes", episodes, "--seed", 7, "--jobs", 2, "--quiet", "--log", log,
                 "--policy-dir", pol])
        assert r.returncode == 0, r.stderr
        got[f"{key} episodes"] = digest_lines(
            log_lines(log, "DRL_EPISODE", drl.episode_t.decode, episode_line))
        got[f"{key} runs"] = digest_lines(log_lines(log, "DRL_RUN", drl.run_t.decode, run_line))
        qtabs = sorted(pol.glob("*.qtab"))
        assert len(qtabs) == runs, qtabs
        got[f"{key} policies"] = digest_files(qtabs)

    qtabs = sorted((w / "ballpush-drl-policies").glob("*.qtab"))
    elog = w / "eval.lcmlog"
    r = run([BIN / "drl-eval", "--problem", "ballpush", "--episodes", 3, "--select-episodes", 2,
             "--seed", 11, "--log", elog, *qtabs])
    assert r.returncode == 0, r.stderr
    got["ballpush-drl eval episodes"] = digest_lines(
        log_lines(elog, "DRL_EVAL", drl.episode_t.decode, episode_line))
    got["ballpush-drl eval steps"] = digest_lines(
        log_lines(elog, "DRL_EVAL_STEP", drl.eval_step_t.decode, step_line))

    out = w / "drl-run01.pol"
    r = run([BIN / "drl-export", "--grid", 3, qtabs[1], out])
    assert r.returncode == 0, r.stderr
    got["ballpush-drl export pol"] = digest_files([out])

    gen = w / "gen.qtab"
    r = run([BIN / "drl-polgen", "drl-ballpush", 5, gen])
    assert r.returncode == 0, r.stderr
    got["polgen drl-ballpush qtab"] = digest_files([gen])
    r = run([BIN / "drl-export", "--grid", 3, gen, w / "gen.pol"])
    assert r.returncode == 0, r.stderr
    got["polgen drl-ballpush pol"] = digest_files([w / "gen.pol"])
    return got


@pytest.mark.parametrize("key", list(PINS))
def test_pinned(digests, key):
    assert digests[key] == PINS[key], (
        f"{key}: results changed (sha256 {digests[key]}, pinned {PINS[key]}); if the change is "
        "meant, pin the new value after checking the results by other means")
