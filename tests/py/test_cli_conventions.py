"""The command-line conventions of drl-train, drl-eval, ballpush_bench, bench-sarsa,
fuzz_proto_parser, drl-track, drl-track-bench, drl-camera, tools/*.sh, the package's console scripts and drl-hil: --help / -h prints a usage with every
option to stdout, exits 0 and creates nothing; an unknown option prints the usage to stderr and
exits 2; numbers are parsed whole and range-checked (message naming the option and the range,
exit 2); options that do not apply are refused; a missing output folder is created, and said."""
import os
import re
import sys

import pytest

from conftest import BIN, BUILD, ROOT, run, tool

PY = sys.executable
TOOLS = ROOT / "tools"

TRAIN_OPTS = ["--problem", "--scheme", "--preset", "--log", "--policy-dir", "--runs",
              "--episodes", "--seed", "--jobs", "--alpha", "--lambda", "--gamma", "--epsilon",
              "--epsilon-decay", "--tau0", "--dec", "--explore", "--trace", "--double-trace",
              "--trace-features", "--rbf-value", "--terminal-bootstrap", "--max-steps",
              "--giveup", "--quiet", "--dry-run", "--help", "--friction", "--wall",
              "--start-noise", "--normalise-command", "--noise"]
EVAL_OPTS = ["--problem", "--episodes", "--select-episodes", "--seed", "--log", "--summary",
             "--random", "--noise", "--quiet", "--help"]

# (command, options its usage must name)
COMMANDS = {
    "drl-train": ([BIN / "drl-train"], TRAIN_OPTS),
    "drl-eval": ([BIN / "drl-eval"], EVAL_OPTS),
    "ballpush_bench": ([BIN / "ballpush_bench"], ["--steps", "--seed", "--help"]),
    "bench-sarsa": ([BIN / "bench-sarsa"], ["--reps", "--help"]),
    "fuzz_proto_parser": ([BIN / "fuzz_proto_parser"],
                          ["-max_total_time", "-runs", "-max_len", "-seed", "--help"]),
    "bench.sh": ([TOOLS / "bench.sh"], ["--list", "--help", "NAME"]),
    "reproduce_mcar3d.sh": ([TOOLS / "reproduce_mcar3d.sh"], ["OUT", "--help", "--dry-run"]),
    "reproduce_ballpush.sh": ([TOOLS / "reproduce_ballpush.sh"], ["OUT", "--help", "--dry-run"]),
    "valgrind_bin.sh": ([TOOLS / "valgrind_bin.sh"], ["BUILD", "OUT", "valgrind"]),
    "reproduce_coordination.sh": ([TOOLS / "reproduce_coordination.sh"],
                                  ["OUT", "--help", "--dry-run"]),
    "drl-coord": ([PY, tool("drl-coord")], ["--table"]),
    "drl-plot": ([PY, tool("drl-plot")], ["--png", "--table", "--eval", "--print"]),
    "drl-seeds": ([PY, tool("drl-seeds")], ["--table", "--name"]),
    "drl-states": ([PY, tool("drl-states")], ["--out", "--policy"]),
    "drl-trajectories": ([PY, tool("drl-trajectories")], ["--png", "--episodes"]),
    "drl-hil-plot": ([PY, tool("drl-hil-plot")], ["--log", "--build", "--out"]),
    "drl-avr-profile": ([PY, tool("drl-avr-profile")], ["-n", "--out", "--build", "--cflags",
                                                        "--lines"]),
    "drl-logs": ([PY, tool("drl-logs")], ["summary"]),
    "drl-presets": ([PY, tool("drl-presets")], ["--paper", "--other", "--name"]),
    "drl-logs summary": ([PY, tool("drl-logs"), "summary"], ["LOG"]),
    "drl-logs export": ([PY, tool("drl-logs"), "export"], ["--csv", "--runs-csv"]),
    "drl-tuning-report": ([PY, tool("drl-tuning-report")], ["--runs", "--episodes", "--jobs"]),
    "reproduce_tuning.sh": ([TOOLS / "reproduce_tuning.sh"], ["OUT", "--help"]),
    "drl-track-cameras": ([PY, tool("drl-track-cameras")], ["--out", "--frames", "--tape",
                                                            "--tape-off", "--intrinsics",
                                                            "--tangential", "--only", "--list"]),
    "slurm-local.sh": ([TOOLS / "slurm-local.sh"], ["up", "down", "status", "env"]),
    "deps_apt.sh": ([TOOLS / "deps_apt.sh"], ["LABEL", "--no-daemons"]),
    "drl-track": ([BIN / "drl-track"], ["--config", "--calibrate", "--device", "--video",
                                        "--image", "--images", "--lcm-in", "--lcm-out", "--csv",
                                        "--print", "--check", "--sample-colours", "--corners",
                                        "--tangential", "--centred-principal",
                                        "--calibrate-intrinsics", "--max-frames", "--threads",
                                        "--help"]),
    "drl-track-bench": ([BIN / "drl-track-bench"], ["--frames", "--passes", "--seed", "--preset",
                                                    "--calib", "--help"]),
    "drl-camera": ([BIN / "drl-camera"], ["--out", "--png", "--truth", "--lcm", "--script",
                                          "--intrinsics-out", "--principal", "--frames", "--k1", "--shadow-at", "--mjpg-quality",
                                          "--front-bgr", "--help"]),
    "drl-field": ([BIN / "drl-field"], ["--lcm", "--wheels", "--poses", "--trials", "--trial-s",
                                        "--hide-s", "--fps", "--jpeg", "--seed", "--results",
                                        "--max-wall-s", "--policy", "--quiet", "--help"]),
    "drl-hil": ([BIN / "drl-hil"], ["--drl", "--crl", "--out", "--poses", "--trials",
                                    "--trial-s", "--hide-s", "--seed", "--firmware", "--fw-elf",
                                    "--link-mode", "--units-per-mps", "--build", "--root",
                                    "--config", "--max-wall-s", "--no-plot",
                                    "--report-only"]),
}


def available(name):
    exe = COMMANDS[name][0][-1] if COMMANDS[name][0][0] != PY else COMMANDS[name][0][1]
    if not exe.exists():
        pytest.skip(f"{exe} not built here")


@pytest.mark.parametrize("flag", ["--help", "-h"])
@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_help_prints_usage_and_does_nothing(name, flag, tmp_path):
    available(name)
    cmd, opts = COMMANDS[name]
    before = set(os.listdir(ROOT))
    r = run([*cmd, flag], cwd=tmp_path, timeout=60, env={**os.environ, "HOME": str(tmp_path)})
    assert r.returncode == 0, r.stderr
    assert r.stdout.lower().startswith("usage"), r.stdout[:200]
    for opt in opts:
        assert opt in r.stdout, f"{name} {flag}: usage does not name {opt}"
    assert r.stderr == ""
    assert [p for p in tmp_path.iterdir() if p.name != ".cache"] == []
    assert set(os.listdir(ROOT)) == before  # nothing made in the repository either


# What each Python tool requires besides options (argparse names missing ones first).
REQUIRED = {"drl-avr-profile": ["p.pol", "s.txt"], "drl-plot": ["x.lcmlog", "--png", "p.png"],
            "drl-seeds": ["d", "--table", "t.md"], "drl-states": ["x", "-o", "s"],
            "drl-trajectories": ["x", "--png", "p"], "drl-coord": ["d", "--table", "t.md"],
            "drl-hil-plot": ["--log", "l", "--out", "o"], "drl-logs": ["summary", "x"],
            "drl-logs summary": ["x"], "drl-presets": ["--paper", "a", "--other", "b"],
            "drl-logs export": ["x", "--csv", "c"], "drl-tuning-report": ["o"]}


@pytest.mark.parametrize("name", sorted(set(COMMANDS) - {"drl-hil"}))
def test_unknown_option_is_a_usage_error(name, tmp_path):
    available(name)
    cmd, _ = COMMANDS[name]
    r = run([*cmd, *REQUIRED.get(name, []), "--no-such-option"], cwd=tmp_path, timeout=60)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert "--no-such-option" in r.stderr
    assert "usage" in r.stderr.lower()
    assert r.stdout == ""
    assert list(tmp_path.iterdir()) == []


def test_drl_hil_unknown_option(tmp_path):
    if not (BIN / "drl-hil").exists():
        pytest.skip("drl-hil not built")
    r = run([BIN / "drl-hil", "--no-such-option"], cwd=tmp_path, timeout=60)
    assert r.returncode == 2 and "--no-such-option" in r.stderr and "usage" in r.stderr


# ---------------------------------------------------------------- numbers

BAD_INTS = ["abc", "nan", "inf", "-5", "99999999999999999999999", "12x", "1e3", "", " 3"]
BAD_REALS = ["abc", "nan", "inf", "-inf", "-5", "1e999", "0.5x", ""]
TRAIN = [BIN / "drl-train", "--problem", "mcar3d", "--scheme", "drl", "--log", "x.lcmlog"]
# --dry-run: a value wrongly accepted fails the test at once instead of starting a training.
CHECK = [*TRAIN, "--dry-run"]


@pytest.mark.parametrize("opt, lo, hi", [
    ("--runs", 1, 100000), ("--episodes", 1, 10000000), ("--jobs", 1, 1024),
    ("--max-steps", 1, 100000000), ("--giveup", 1, 1 << 60)])
@pytest.mark.parametrize("value", BAD_INTS)
def test_drl_train_integers(opt, lo, hi, value, tmp_path):
    r = run([*CHECK, opt, value], cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert f"drl-train: {opt} {value}" in r.stderr
    assert f"wants an integer in {lo}..{hi}" in r.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("value", ["abc", "-1", "18446744073709551616", "1.5", "", "+-1"])
def test_seeds_are_unsigned_64_bit(value, tmp_path):
    r = run([*CHECK, "--seed", value], cwd=tmp_path)
    assert r.returncode == 2
    assert "wants an integer in 0..18446744073709551615" in r.stderr
    r = run([BIN / "drl-eval", "--problem", "ballpush", "--random", "drl", "--seed", value],
            cwd=tmp_path)
    assert r.returncode == 2
    assert f"drl-eval: --seed {value}" in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_drl_eval_seed_abc_is_refused(tmp_path):
    """drl-eval --seed abc used to run with seed 0."""
    r = run([BIN / "drl-eval", "--problem", "ballpush", "--random", "drl", "--seed", "abc"],
            cwd=tmp_path)
    assert r.returncode == 2
    assert r.stderr.startswith(
        "drl-eval: --seed abc: not an integer; wants an integer in 0..18446744073709551615")
    assert r.stdout == ""


@pytest.mark.parametrize("opt, lo, hi, extra", [
    ("--alpha", 0, 10, []), ("--lambda", 0, 1, []), ("--gamma", 0, 1, []),
    ("--epsilon", 0, 1, []), ("--epsilon-decay", 0, 1, []),
    ("--tau0", 0, 1e6, ["--explore", "softmax"]), ("--dec", 0, 1e6, ["--explore", "softmax"])])
@pytest.mark.parametrize("value", BAD_REALS)
def test_drl_train_reals(opt, lo, hi, extra, value, tmp_path):
    r = run([*CHECK, *extra, opt, value], cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert f"drl-train: {opt} {value}" in r.stderr
    assert f"wants a number in [{lo:g}, {hi:g}]" in r.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("opt, range_text", [("--friction", "(0, 1]"),
                                             ("--start-noise", "[0, 0.5)")])
@pytest.mark.parametrize("value", BAD_REALS)
def test_mcar3d_options(opt, range_text, value, tmp_path):
    r = run([*CHECK, opt, value], cwd=tmp_path)
    assert r.returncode == 2
    assert opt in r.stderr and range_text in r.stderr


@pytest.mark.parametrize("opt, lo, hi", [("--episodes", 1, 100000000),
                                         ("--select-episodes", 1, 100000000)])
@pytest.mark.parametrize("value", BAD_INTS)
def test_drl_eval_counts(opt, lo, hi, value, tmp_path):
    r = run([BIN / "drl-eval", "--problem", "ballpush", "--random", "drl", opt, value],
            cwd=tmp_path)
    assert r.returncode == 2
    assert f"drl-eval: {opt} {value}" in r.stderr and f"in {lo}..{hi}" in r.stderr


@pytest.mark.parametrize("cmd, message", [
    ([BIN / "ballpush_bench", "--steps", "0"], "--steps 0: out of range; wants an integer in 1..1000000000"),
    ([BIN / "ballpush_bench", "--steps", "nan"], "--steps nan: not an integer"),
    ([BIN / "ballpush_bench", "--seed", "-3"], "--seed -3: negative"),
    ([BIN / "ballpush_bench", "100x"], "STEPS 100x: not an integer"),
    ([BIN / "ballpush_bench", "10", "1", "extra"], "unexpected argument 'extra'"),
    ([BIN / "bench-sarsa", "--reps", "0"], "--reps 0: out of range; wants an integer in 10..100000000"),
    ([BIN / "bench-sarsa", "--reps", "inf"], "--reps inf: not an integer"),
    ([BIN / "bench-sarsa", "1e9"], "REPS 1e9: not an integer"),
    ([BIN / "fuzz_proto_parser", "-max_total_time=abc"], "-max_total_time=abc: wants a whole integer >= 0"),
    ([BIN / "fuzz_proto_parser", "-max_total_time=-1"], "-max_total_time=-1: wants a whole integer >= 0"),
    ([BIN / "fuzz_proto_parser", "-runs=5x"], "-runs=5x: wants a whole integer >= -1"),
    ([PY, tool("drl-trajectories"), "x.lcmlog", "--png", "p.png", "--episodes", "0"],
     "argument --episodes: 0 is out of range; wants an integer in 1..1000"),
    ([PY, tool("drl-trajectories"), "x.lcmlog", "--png", "p.png", "--episodes", "nan"],
     "argument --episodes: 'nan' is not an integer"),
    ([PY, tool("drl-states"), "x.lcmlog", "-o", "s.txt", "--policy", "-2"],
     "argument --policy: -2 is out of range; wants an integer >= -1"),
    ([PY, tool("drl-avr-profile"), "p.pol", "s.txt", "-n", "5000"],
     "argument -n: 5000 is out of range; wants an integer in 1..2000"),
    ([PY, tool("drl-avr-profile"), "p.pol", "s.txt", "--lines", "-1"],
     "argument --lines: -1 is out of range"),
    ([BIN / "drl-hil", "--drl", "p.qtab", "--trial-s", "nan"],
     "argument --trial-s: nan is not finite; wants a number in (0, 3600]"),
    ([BIN / "drl-hil", "--drl", "p.qtab", "--trial-s", "0"], "argument --trial-s: 0 is out of range"),
    ([BIN / "drl-hil", "--drl", "p.qtab", "--trials", "-1"], "argument --trials: -1 is out of range"),
    ([BIN / "drl-hil", "--drl", "p.qtab", "--hide-s", "inf"], "argument --hide-s: inf is not finite"),
    ([BIN / "drl-hil", "--drl", "p.qtab", "--max-wall-s", "-5"], "argument --max-wall-s: -5 is out of range"),
    ([BIN / "drl-hil", "--drl", "p.qtab", "--units-per-mps", "abc"], "argument --units-per-mps: 'abc' is not a number"),
    ([BIN / "drl-hil", "--drl", "p.qtab", "--poses", "abc"], "argument --poses: 'abc': wants poses in 0..6"),
    ([BIN / "drl-hil", "--drl", "p.qtab", "--poses", "0-9"], "argument --poses: '0-9': wants poses in 0..6"),
    ([BIN / "drl-track", "--config", "c.yml", "--image", "i.png", "--threads", "0"],
     "drl-track: --threads 0: out of range; wants an integer in 1..64"),
    ([BIN / "drl-track", "--calibrate", "c.yml", "--image", "i.png", "--camera-height", "inf"],
     "drl-track: --camera-height inf: not finite; wants a number in [0.2, 20]"),
    ([BIN / "drl-track", "--calibrate", "c.yml", "--image", "i.png", "--corners", "1,2,3,4,5,6,7,"],
     "drl-track: --corners 1,2,3,4,5,6,7,: value 8 '' is not a number; wants 8 comma-separated"),
    ([BIN / "drl-track", "--config", "c.yml", "--image", "i.png", "--csv", "new/x.csv", "--bogus"],
     "drl-track: unknown option --bogus"),
    ([BIN / "drl-track-bench", "--passes", "1e3"],
     "drl-track-bench: --passes 1e3: not an integer; wants an integer in 1..1000"),
    ([BIN / "drl-track-bench", "--calib", "none"],
     "drl-track-bench: --calib none: not one of: exact, self, intrinsics"),
    ([BIN / "drl-camera", "--png", "new/x.png", "--k1", "nan"],
     "drl-camera: --k1 nan: not a number; wants a number in [-0.9, 0.9]"),
    ([BIN / "drl-camera", "--png", "x.png", "--ball-bgr", "20,110,256"],
     "drl-camera: --ball-bgr 20,110,256: value 3 (256) out of range; wants 3 comma-separated "
     "numbers in [0, 255]"),
    ([BIN / "drl-camera", "--png", "x.png", "--seed", "-1"],
     "drl-camera: --seed -1: out of range; wants an integer in 0..9007199254740992"),
    ([TOOLS / "bench.sh", "no-such-bench"], "no benchmark 'no-such-bench'"),
    ([TOOLS / "reproduce_mcar3d.sh", "out", "--runs", "abc"], "--runs abc: not an integer"),
    ([TOOLS / "reproduce_ballpush.sh", "out", "--episodes", "-1"], "--episodes -1: out of range"),
    ([TOOLS / "reproduce_mcar3d.sh", "out", "--log", "x"], "--log is set by this script"),
    ([TOOLS / "reproduce_ballpush.sh", "out", "--scheme=drl"], "--scheme is set by this script"),
])
def test_bad_values_are_usage_errors(cmd, message, tmp_path):
    exe = cmd[1] if cmd[0] == PY else cmd[0]
    if not exe.exists():
        pytest.skip(f"{exe} not built")
    r = run(cmd, cwd=tmp_path, timeout=60)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert message in r.stderr
    assert "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_reproduce_refuses_bad_extra_seeds(tmp_path):
    r = run([TOOLS / "reproduce_mcar3d.sh", tmp_path / "out"], cwd=tmp_path,
            env={**os.environ, "MCAR3D_EXTRA_SEEDS": "2 x3"})
    assert r.returncode == 2
    assert "MCAR3D_EXTRA_SEEDS: 'x3' is not a seed" in r.stderr
    assert not (tmp_path / "out").exists()


# ---------------------------------------------------------------- options that do not apply

@pytest.mark.parametrize("args, message", [
    (["--problem", "mcar3d", "--scheme", "drl", "--tau0", "3"],
     "option --tau0 does not apply: mcar3d drl explores epsilon-greedy"),
    (["--problem", "mcar3d", "--scheme", "crl9", "--dec", "2"],
     "option --dec does not apply: mcar3d crl9 explores epsilon-greedy"),
    (["--problem", "ballpush", "--scheme", "drl", "--epsilon", "0.1"],
     "option --epsilon does not apply: ballpush drl explores softmax"),
    (["--problem", "ballpush", "--scheme", "crl", "--epsilon-decay", "0.9"],
     "option --epsilon-decay does not apply: ballpush crl explores softmax"),
    (["--problem", "ballpush", "--scheme", "drl", "--friction", "1"],
     "option --friction does not apply to problem ballpush"),
    (["--problem", "mcar3d", "--scheme", "drl", "--noise", "off"],
     "option --noise does not apply to problem mcar3d"),
    (["--problem", "mcar3d", "--scheme", "drl", "extra"], "unexpected argument 'extra'"),
])
def test_drl_train_refuses_options_that_do_not_apply(args, message, tmp_path):
    r = run([BIN / "drl-train", *args, "--log", "x.lcmlog", "--dry-run"], cwd=tmp_path)
    assert r.returncode == 2
    assert message in r.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("args, printed", [
    pytest.param(["--runs", "7", "--alpha", "0.3", "--log", "a/b/x.lcmlog"],
                 ["mcar3d drl (preset paper): 7 runs x 300 episodes", "alpha 0.3",
                  "policies in a/b/policies/"], id="configuration"),
    # softmax on mcar3d takes --tau0 and --dec
    pytest.param(["--explore", "softmax", "--tau0", "3", "--dec", "2"],
                 ["softmax: tau0 3, dec 2"], id="softmax_on_mcar3d_takes_tau0"),
])
def test_dry_run_prints_the_configuration_and_writes_nothing(args, printed, tmp_path):
    r = run([*TRAIN, *args, "--dry-run"], cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    for text in printed:
        assert text in r.stdout
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def one_policy(tmp_path_factory):
    d = tmp_path_factory.mktemp("pol")
    r = run([BIN / "drl-train", "--problem", "ballpush", "--scheme", "drl", "--runs", 1,
             "--episodes", 2, "--quiet", "--log", d / "t.lcmlog"])
    assert r.returncode == 0, r.stderr
    return d / "policies" / "drl-run00.qtab"


@pytest.mark.parametrize("args, message", [
    (["--problem", "mcar3d", "--random", "drl", "--noise", "off"],
     "--noise: this problem has no noise switch"),
    (["--problem", "ballpush", "--random", "drl", "--select-episodes", "5"],
     "option --select-episodes does not apply"),
    (["--problem", "ballpush", "--select-episodes", "5", "POLICY"],
     "option --select-episodes does not apply"),
    (["--problem", "ballpush", "--random", "drl", "POLICY"], "not both"),
])
def test_drl_eval_refuses_options_that_do_not_apply(args, message, one_policy, tmp_path):
    args = [str(one_policy) if a == "POLICY" else a for a in args]
    r = run([BIN / "drl-eval", *args, "--log", "e.lcmlog"], cwd=tmp_path)
    assert r.returncode == 2
    assert message in r.stderr
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- output folders

def test_missing_output_folders_are_created_and_said(tmp_path):
    r = run([*TRAIN[:-1], "new/dir/t.lcmlog", "--runs", 1, "--episodes", 1, "--quiet"],
            cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "drl-train: created directory new/dir for --log" in r.stderr
    assert "drl-train: created directory new/dir/policies for --policy-dir" in r.stderr
    assert (tmp_path / "new" / "dir" / "t.lcmlog").is_file()
    r = run([BIN / "drl-eval", "--problem", "mcar3d", "--random", "crl5", "--episodes", 1,
             "--quiet", "--log", "e/v/e.lcmlog", "--summary", "s/s.txt"], cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "drl-eval: created directory e/v for --log" in r.stderr
    assert "drl-eval: created directory s for --summary" in r.stderr
    assert (tmp_path / "s" / "s.txt").read_text().startswith("mcar3d crl5: random policy")
    # A second run into the folders that now exist says nothing about them.
    r = run([*TRAIN[:-1], "new/dir/t.lcmlog", "--runs", 1, "--episodes", 1, "--quiet"],
            cwd=tmp_path)
    assert r.returncode == 0 and "created directory" not in r.stderr
    r = run([PY, tool("drl-states"), "e/v/e.lcmlog", "-o", "st/states.txt"],
            cwd=tmp_path, env={**os.environ, "DRL_BUILD": str(BUILD)})
    assert r.returncode == 0, r.stderr
    assert "drl-states: created directory st for --out" in r.stderr


def test_an_output_folder_that_is_a_file_is_an_error(tmp_path):
    (tmp_path / "f").write_text("")
    r = run([BIN / "drl-eval", "--problem", "mcar3d", "--random", "drl", "--episodes", 1,
             "--log", "f/e.lcmlog"], cwd=tmp_path)
    assert r.returncode == 1
    assert "drl-eval: --log: f exists and is not a directory" in r.stderr


# ---------------------------------------------------------------- hil_plot

def test_hil_plot_without_log_is_a_usage_error(tmp_path):
    r = run([PY, tool("drl-hil-plot"), "--out", tmp_path], cwd=tmp_path)
    assert r.returncode == 2
    assert "the following arguments are required: --log" in r.stderr
    assert "Traceback" not in r.stderr


def test_hil_plot_reads_the_types_of_the_package(tmp_path, one_policy):
    """The message types come with the package: no build folder is needed to read a log."""
    log = one_policy.parent.parent / "t.lcmlog"  # a training log: no DRL_SIM_POSE in it
    for build in (BUILD, tmp_path / "nowhere"):
        r = run([PY, tool("drl-hil-plot"), "--log", log, "--out", tmp_path / "o"], cwd=tmp_path,
                env={**os.environ, "DRL_BUILD": str(build)})
        assert r.returncode == 1
        assert "no DRL_SIM_POSE messages" in r.stderr and "Traceback" not in r.stderr


def test_tools_run_directly_use_the_venv(tmp_path):
    """A console script started with a stock PATH (no venv activated) runs in .venv."""
    venv = ROOT / ".venv" / "bin" / "python"
    if not venv.exists():
        pytest.skip("no .venv")
    r = run(["/usr/bin/env", "-i", "PATH=/usr/bin:/bin", f"DRL_BUILD={BUILD}",
             tool("drl-logs"), "summary", "/etc/hostname"], cwd=tmp_path)
    assert r.returncode == 1
    assert "not an LCM log" in r.stderr and "Traceback" not in r.stderr


def test_every_tool_is_covered_here():
    """A new script in tools/ or console script of the package gets its --help and
    unknown-option checks by being listed above (drl-sweep: tests/py/test_sweep.py)."""
    import tomllib
    libraries = {"reproduce_lib.sh", "netns.sh"}  # sourced
    scripts = {p.name for p in TOOLS.iterdir() if p.suffix in (".py", ".sh")} - libraries
    scripts |= set(tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"])
    scripts -= {"drl-sweep"}
    assert scripts <= set(COMMANDS), sorted(scripts - set(COMMANDS))


# ---------------------------------------------------------------- drl-field

FIELD_INTS = ["", "-1", "1.5", "5x", "1e400", "99999999999999999999999"]
FIELD_REALS = ["", "nan", "inf", "-inf", "5x", "1e400"]


@pytest.fixture(scope="module")
def field_policy(tmp_path_factory):
    pol = tmp_path_factory.mktemp("field") / "p.qtab"
    r = run([BIN / "drl-polgen", "drl-ballpush", 3, pol])
    assert r.returncode == 0, r.stderr
    return pol


@pytest.mark.parametrize("opt, value", [(o, v) for o in ("--trials", "--jpeg", "--seed")
                                        for v in FIELD_INTS]
                         + [(o, v) for o in ("--units-per-mps", "--trial-s", "--hide-s", "--fps",
                                             "--max-wall-s") for v in FIELD_REALS + ["-1"]])
def test_drl_field_numbers(opt, value, tmp_path):
    """Every number of drl-field is parsed whole and range-checked before anything starts
    (they were read with atoi/atof: "5x" ran as 5, "" as 0, --seed -1 as 2^64-1)."""
    r = run([BIN / "drl-field", "--wheels", "/dev/null", opt, value], cwd=tmp_path, timeout=20)
    assert r.returncode == 2, (opt, value, r.stderr)
    assert opt in r.stderr and repr(value)[1:-1] in r.stderr, r.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("poses", ["", "7", "0-", "-1", "3-1", "0,3-1", "0,,1", "0,", "a", "0-99",
                                   "+1", "0,0,0,0,0,0,0,0"])
def test_drl_field_poses_list(poses, field_policy, tmp_path):
    r = run([BIN / "drl-field", "--policy", field_policy, "--poses", poses], cwd=tmp_path,
            timeout=20)
    assert r.returncode == 2 and "--poses" in r.stderr and "0..6" in r.stderr, r.stderr


def test_drl_field_poses_list_accepted(field_policy, tmp_path):
    out = tmp_path / "r.csv"
    r = run([BIN / "drl-field", "--policy", field_policy, "--poses", "1-2,5", "--trials", 1,
             "--trial-s", 1, "--quiet", "--results", out], cwd=tmp_path, timeout=60)
    assert r.returncode == 0, r.stderr
    rows = out.read_text().splitlines()[1:]
    assert [row.split(",")[2] for row in rows] == ["1", "2", "5"]


@pytest.mark.parametrize("opt, value", [("--lcm", "memq://"), ("--image-channel", "X"),
                                        ("--pose-channel", "X"), ("--wheels", "/dev/null"),
                                        ("--fps", "30"), ("--jpeg", "0"), ("--hide-s", "1"),
                                        ("--max-wall-s", "5"), ("--units-per-mps", "500")])
def test_drl_field_refuses_camera_options_with_policy(opt, value, field_policy, tmp_path):
    """--policy runs the trials in process: the camera run's options would be ignored."""
    r = run([BIN / "drl-field", "--policy", field_policy, opt, value], cwd=tmp_path, timeout=20)
    assert r.returncode == 2, r.stderr
    assert f"{opt} does not apply with --policy" in r.stderr


def test_drl_field_results_onto_the_policy(field_policy, tmp_path):
    pol = tmp_path / "p.qtab"
    pol.write_bytes(field_policy.read_bytes())
    r = run([BIN / "drl-field", "--policy", pol, "--results", tmp_path / "." / "p.qtab"],
            cwd=tmp_path, timeout=20)
    assert r.returncode == 2 and "is the input --policy" in r.stderr, r.stderr
    assert pol.read_bytes() == field_policy.read_bytes()


def test_drl_field_interrupted_keeps_old_results(field_policy, tmp_path):
    """SIGINT in a --policy run: exit 1, said, and an existing results file kept as it was
    (written whole at the end, not line by line over the old one)."""
    import signal
    import subprocess
    import time
    out = tmp_path / "r.csv"
    out.write_text("old results\n")
    p = subprocess.Popen([str(BIN / "drl-field"), "--policy", str(field_policy), "--trials",
                          "1000000", "--results", str(out)], stderr=subprocess.PIPE, text=True)
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    err = p.communicate(timeout=20)[1]
    assert p.returncode == 1 and "interrupted after" in err and "no results written" in err, err
    assert out.read_text() == "old results\n"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["r.csv"]


@pytest.mark.parametrize("a, b", [("--png", "--truth"), ("--out", "--truth"), ("--out", "--png")])
def test_drl_camera_refuses_two_outputs_in_one_file(a, b, tmp_path):
    """--png x.png --truth ./x.png wrote the picture and then the CSV over it, exit 0."""
    r = run([BIN / "drl-camera", "--frames", 1, a, "x.png", b, "./x.png"], cwd=tmp_path,
            timeout=60)
    assert r.returncode == 2, r.stderr
    assert f"{a} and {b} are the same file ./x.png" in r.stderr
    assert list(tmp_path.iterdir()) == []
