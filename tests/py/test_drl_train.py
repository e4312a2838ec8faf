"""drl-train as a user runs it: arguments, outputs, determinism over --jobs."""
import pytest

from conftest import program, run, start_mcar3d_training, stop_process, wait_until
from decrl import logs as drl_logs


def records(path):
    """Every event of a log less what is measured: the run records' wall time and every
    record's wall-clock stamp (event timestamp and utime)."""
    drl = drl_logs.import_types()
    out = []
    for ch, _, data in drl_logs.events(str(path)):
        m = (drl.run_t if ch == "DRL_RUN" else drl.episode_t).decode(data)
        m.utime = 0
        if ch == "DRL_RUN":
            m.wall_s = 0.0
        out.append((ch, m.encode()))
    return out


@pytest.mark.parametrize("args, message", [
    ([], "--problem and --scheme are required"),
    (["--problem", "mcar3d"], "--problem and --scheme are required"),
    (["--problem", "cartpole", "--scheme", "drl", "--log", "x"], "unknown problem 'cartpole'"),
    (["--problem", "mcar3d", "--scheme", "crl7", "--log", "x"], "unknown scheme"),
    (["--problem", "mcar3d", "--scheme", "drl"], "--log FILE.lcmlog is required"),
    (["--problem", "mcar3d", "--scheme", "drl", "--log", "x", "--runs", "0"], "--runs 0"),
    (["--problem", "mcar3d", "--scheme", "drl", "--log", "x", "--alpha", "fast"], "--alpha fast"),
    (["--problem", "mcar3d", "--scheme", "drl", "--log", "x", "--lambda", "1.5"],
     "--lambda 1.5: out of range; wants a number in [0, 1]"),
    (["--problem", "mcar3d", "--scheme", "drl", "--log", "x", "--trace", "dutch"],
     "--trace dutch: not one of: accumulate, replace"),
    (["--problem", "mcar3d", "--scheme", "drl", "--log", "x", "--frobnicate", "1"],
     "unknown option --frobnicate"),
    (["--problem", "mcar3d", "--scheme", "drl", "--log", "x", "--friction", "2"], "--friction"),
    (["--problem", "mcar3d", "--scheme", "drl", "--log", "x", "--seed"], "needs a value"),
    (["--problem", "mcar3d", "--scheme", "drl", "--preset", "fancy", "--log", "x"],
     "unknown preset"),
    (["--problem", "mcar3d", "--scheme", "drl", "--log", "x", "--features", "hat"],
     "--features hat: not one of: gauss, compact, tiles"),
    (["--problem", "mcar3d", "--scheme", "drl", "--log", "x", "--support", "1.5"],
     "--support does not apply to --features gauss"),
    (["--problem", "mcar3d", "--scheme", "drl", "--log", "x", "--features", "compact",
      "--tilings", "4"], "--tilings does not apply to --features compact"),
    (["--problem", "mcar3d", "--scheme", "drl", "--log", "x", "--features", "compact",
      "--support", "0.5"], "--support 0.5: out of range"),
    (["--problem", "mcar3d", "--scheme", "drl", "--log", "x", "--features", "compact",
      "--support", "3"], "too many features"),
    (["--problem", "mcar3d", "--scheme", "drl", "--log", "x", "--trace-cutoff", "0.1"],
     "--trace-cutoff does not apply to --features gauss"),
])
def test_bad_arguments_fail_clearly(drl_train, tmp_path, args, message):
    r = run([drl_train, *args], cwd=tmp_path)
    assert r.returncode == 2
    assert message in r.stderr
    assert not (tmp_path / "x").exists()


def test_unwritable_log_is_an_error(drl_train, tmp_path):
    (tmp_path / "afile").write_text("")
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", "1", "--episodes",
             "1", "--log", tmp_path / "afile" / "x.lcmlog", "--policy-dir", tmp_path / "p"])
    assert r.returncode == 1
    assert f"{tmp_path / 'afile'} exists and is not a directory" in r.stderr
    assert not (tmp_path / "p").exists()


def test_help_lists_options(drl_train):
    r = run([drl_train, "--help"])
    assert r.returncode == 0
    for opt in ("--problem", "--scheme", "--runs", "--jobs", "--alpha", "--trace",
                "--double-trace", "--friction"):
        assert opt in r.stdout


def test_same_seed_same_log_for_any_jobs(drl_train, tmp_path):
    logs = []
    for jobs in (1, 2, 3):
        log = tmp_path / f"j{jobs}.lcmlog"
        r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", 4,
                 "--episodes", 6, "--jobs", jobs, "--quiet", "--log", log,
                 "--policy-dir", tmp_path / f"p{jobs}"])
        assert r.returncode == 0, r.stderr
        logs.append(log)
    assert len(records(logs[0])) == 4 * 6 + 4
    assert records(logs[0]) == records(logs[1]) == records(logs[2])
    for run_index in range(4):
        a = (tmp_path / "p1" / f"drl-run{run_index:02d}.qtab").read_bytes()
        assert a == (tmp_path / "p2" / f"drl-run{run_index:02d}.qtab").read_bytes()
    other = tmp_path / "seed2.lcmlog"
    run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", 4, "--episodes", 6,
         "--seed", 2, "--quiet", "--log", other, "--policy-dir", tmp_path / "p4"])
    assert records(other) != records(logs[0])


def test_log_contents_and_summary(drl_train, tmp_path):
    log = tmp_path / "crl9.lcmlog"
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "crl9", "--runs", 2, "--episodes",
             5, "--quiet", "--log", log])
    assert r.returncode == 0, r.stderr
    assert "Q memory cells: 26244" in r.stdout
    assert "time to threshold -240.91" in r.stdout
    data = drl_logs.load([log])
    s = data[("mcar3d", "crl9")]
    assert s.paper_index.shape == (2, 5)
    # CRL's paper index is its episode return; -(steps - 1) at the goal, -steps at the cap.
    assert (s.paper_index == s.global_return).all()
    reached = s.goal
    assert ((s.global_return == -(s.steps - 1)) | ~reached).all()
    assert ((s.global_return == -s.steps) | reached).all()
    info = s.runs_info[0]
    assert info.q_cells == 26244 and list(info.cores) == [9, 6, 9, 6]
    assert s.params()["alpha"] == pytest.approx(0.2)
    assert (tmp_path / "policies" / "crl9-run01.qtab").exists()


def test_drl_index_is_mean_of_agent_returns(small_logs):
    data = drl_logs.load(small_logs)
    s = data[("mcar3d", "drl")]
    assert (s.paper_index >= s.global_return).all()
    assert s.runs_info[0].q_cells == 17496
    assert data[("mcar3d", "crl5")].runs_info[0].q_cells == 14580


def test_killed_training_keeps_finished_runs(drl_train, tmp_path):
    """SIGKILL mid-training: every run written before is complete in the log and on disk."""
    import signal
    log = tmp_path / "k.lcmlog"
    p = start_mcar3d_training(drl_train, "crl9", 40, "--log", log)
    try:
        # the first run takes about a second in Release, much longer in the sanitizer build
        one_run = wait_until(p, lambda: log.exists() and b"DRL_RUN" in log.read_bytes(), 600)
        assert p.poll() is None, "training finished before it could be killed"
        assert one_run, "no run finished in 600 s"
        p.send_signal(signal.SIGKILL)
    finally:
        stop_process(p)
    data = drl_logs.load([log])
    s = data[("mcar3d", "crl9")]
    assert 1 <= s.nruns < 40
    assert s.nepisodes == 40 and len(s.runs_info) == s.nruns
    for r in range(s.nruns):
        assert (tmp_path / "policies" / f"crl9-run{r:02d}.qtab").exists()
    # A policy file is whole or absent (written beside and renamed), never half-written.
    sizes = {f.stat().st_size for f in (tmp_path / "policies").glob("*.qtab")}
    assert len(sizes) == 1


@pytest.mark.parametrize("features, params", [
    (["--features", "compact", "--support", "1.5"], {"features": 1, "support": 1.5}),
    (["--features", "tiles", "--tilings", "4", "--tile-width", "3"],
     {"features": 2, "tilings": 4, "tile_width": 3}),
])
def test_compact_features_recorded_and_evaluated(drl_train, tmp_path, features,
                                                  params):
    """A compact representation is in the manifest and every run record, its policy is a
    version 2 .qtab that drl-eval evaluates, and runs are the same for any --jobs."""
    import json
    outs = []
    for jobs in (1, 2):
        out = tmp_path / f"j{jobs}"
        r = run([drl_train, "--problem", "ballpush", "--scheme", "drl", "--runs", 2,
                 "--episodes", 4, "--jobs", jobs, "--quiet", "--out", out, *features])
        assert r.returncode == 0, r.stderr
        outs.append(out)
    assert records(outs[0] / "train.lcmlog") == records(outs[1] / "train.lcmlog")
    cfg = json.loads((outs[0] / "manifest.json").read_text())["config"]
    assert cfg["features"] == features[1]
    data = drl_logs.load([outs[0] / "train.lcmlog"])
    got = data[("ballpush", "drl")].params()
    for k, v in params.items():
        assert got[k] == pytest.approx(v)
    pol = outs[0] / "policies" / "drl-run00.qtab"
    assert pol.read_bytes()[8] == 2
    r = run([program("drl-eval"), "--problem", "ballpush", "--episodes", 3, pol])
    assert r.returncode == 0, r.stderr


@pytest.mark.parametrize("problem, support", [("mcar3d", 1.5), ("ballpush", 1.0)])
def test_compact_default_support_per_problem(drl_train, tmp_path, problem, support):
    """--features compact without --support: 1.5 spacings for the mountain car (where 1 learns
    worse), 1 for ball pushing (the robot's cheap decision)."""
    r = run([drl_train, "--problem", problem, "--scheme", "drl", "--runs", 1, "--episodes", 1,
             "--quiet", "--features", "compact", "--out", tmp_path / "o"])
    assert r.returncode == 0, r.stderr
    got = drl_logs.load([tmp_path / "o" / "train.lcmlog"])[(problem, "drl")].params()
    assert got["features"] == 1 and got["support"] == pytest.approx(support)


def test_dense_default_record_has_no_feature_params(drl_train, tmp_path):
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", 1, "--episodes", 2,
             "--quiet", "--out", tmp_path / "o"])
    assert r.returncode == 0, r.stderr
    got = drl_logs.load([tmp_path / "o" / "train.lcmlog"])[("mcar3d", "drl")].params()
    assert "features" not in got and "support" not in got
    assert (tmp_path / "o" / "policies" / "drl-run00.qtab").read_bytes()[8] == 1


def test_diverged_runs_are_marked_in_the_manifest(drl_train, tmp_path):
    """A run whose weights blow up (alpha 1 with lambda 1 on the dense mountain car) is saved,
    marked diverged in its manifest record with the first bad weight named, counted in the
    summary and named on stderr; the mark agrees with drl-eval, which refuses exactly those
    policies; a sane training marks none."""
    import json
    out = tmp_path / "bad"
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", 2, "--episodes", 3,
             "--alpha", 1, "--lambda", 1, "--quiet", "--out", out])
    assert r.returncode == 0, r.stderr
    assert "2 of 2 run(s) diverged (run 0, 1)" in r.stderr
    m = json.loads((out / "manifest.json").read_text())
    assert m["summary"]["diverged_runs"] == 2
    for rec in m["run_results"]:
        assert rec["diverged"] is True and "weight" in rec["diverged_why"]
        pol = out / rec["policy"]
        assert pol.exists()
        ev = run([program("drl-eval"), "--problem", "mcar3d", "--episodes", 1, pol])
        assert ev.returncode != 0 and "weight" in ev.stderr
    good = tmp_path / "good"
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", 2, "--episodes", 3,
             "--quiet", "--out", good])
    assert r.returncode == 0 and "run(s) diverged" not in r.stderr, r.stderr
    m = json.loads((good / "manifest.json").read_text())
    assert m["summary"]["diverged_runs"] == 0
    assert [rec["diverged"] for rec in m["run_results"]] == [False, False]
    assert "diverged_why" not in m["run_results"][0]
    ev = run([program("drl-eval"), "--problem", "mcar3d", "--episodes", 1,
              good / m["run_results"][0]["policy"]])
    assert ev.returncode == 0, ev.stderr


def test_stop_after_then_resume_is_the_uninterrupted_training(drl_train, tmp_path):
    """--stop-after N trains the first N runs and leaves a "stopped" experiment; --resume (with
    a later --stop-after, then without) finishes it into the same records, policies and
    configuration hash as one uninterrupted training."""
    import json
    base = ["--problem", "mcar3d", "--scheme", "drl", "--runs", 4, "--episodes", 5, "--quiet"]
    part = tmp_path / "part"
    r = run([drl_train, *base, "--stop-after", 2, "--out", part])
    assert r.returncode == 0, r.stderr
    assert f"stopped after 2 of 4 runs (--stop-after 2); drl-train --resume {part}" in r.stderr
    m = json.loads((part / "manifest.json").read_text())
    assert (m["status"], m["runs_done"]) == ("stopped", 2)
    assert sorted(p.name for p in (part / "policies").glob("*.qtab")) == [
        "drl-run00.qtab", "drl-run01.qtab"]
    r = run([drl_train, "--resume", part, "--stop-after", 3, "--quiet"])
    assert r.returncode == 0, r.stderr
    assert json.loads((part / "manifest.json").read_text())["runs_done"] == 3
    r = run([drl_train, "--resume", part, "--quiet"])
    assert r.returncode == 0, r.stderr
    whole = tmp_path / "whole"
    r = run([drl_train, *base, "--out", whole])
    assert r.returncode == 0, r.stderr
    mp, mw = (json.loads((d / "manifest.json").read_text()) for d in (part, whole))
    assert mp["status"] == mw["status"] == "complete"
    assert mp["config_hash"] == mw["config_hash"]
    assert records(part / "train.lcmlog") == records(whole / "train.lcmlog")
    for k in range(4):
        name = f"drl-run{k:02d}.qtab"
        assert (part / "policies" / name).read_bytes() == (whole / "policies" / name).read_bytes()


def test_stop_after_needs_an_experiment_folder(drl_train, tmp_path):
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", 2, "--episodes", 2,
             "--stop-after", 1, "--log", tmp_path / "x.lcmlog"])
    assert r.returncode == 2 and "--stop-after needs --out" in r.stderr
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--stop-after", 0,
             "--out", tmp_path / "o"])
    assert r.returncode == 2 and "--stop-after" in r.stderr


@pytest.mark.parametrize("extra, message", [
    (["--log", "x.lcmlog"], "--stop-after does not go with --log"),
    (["--policy-dir", "pols"], "--stop-after does not go with --policy-dir"),
])
@pytest.mark.parametrize("dry", [False, True])
def test_stop_after_refuses_what_resume_cannot_finish(drl_train, tmp_path, extra, message, dry):
    """An experiment whose log or policies are outside its --out folder cannot be resumed, so
    --stop-after is refused with them before anything is trained (and --dry-run says so)."""
    extra = [str(tmp_path / e) if i % 2 else e for i, e in enumerate(extra)]
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", 2, "--episodes", 2,
             "--stop-after", 1, "--out", tmp_path / "o", *extra,
             *(["--dry-run"] if dry else [])])
    assert r.returncode == 2 and message in r.stderr, r.stderr
    assert not (tmp_path / "o" / "manifest.json").exists()


def test_resume_trains_again_a_kept_run_whose_policy_is_damaged(drl_train, tmp_path):
    """A finished run's policy file cut short after the training stopped is not kept: that run
    (and the ones after it, the log keeping runs in order) is trained again, into the file an
    uninterrupted training writes."""
    base = ["--problem", "mcar3d", "--scheme", "crl5", "--runs", 4, "--episodes", 3, "--quiet"]
    part, whole = tmp_path / "part", tmp_path / "whole"
    assert run([drl_train, *base, "--stop-after", 3, "--out", part]).returncode == 0
    assert run([drl_train, *base, "--out", whole]).returncode == 0
    bad = part / "policies" / "crl5-run01.qtab"
    bad.write_bytes(bad.read_bytes()[:100])
    r = run([drl_train, "--resume", part, "--quiet"])
    assert r.returncode == 0, r.stderr
    assert f"{bad}: file truncated; run 1 is trained again, and the runs after it" in r.stderr
    assert "1 of 4 runs kept" in r.stderr
    assert records(part / "train.lcmlog") == records(whole / "train.lcmlog")
    for k in range(4):
        name = f"crl5-run{k:02d}.qtab"
        assert (part / "policies" / name).read_bytes() == (whole / "policies" / name).read_bytes()


def test_resume_names_a_changed_run_count(drl_train, tmp_path):
    """A manifest whose command was edited to another --runs than its log's runs were trained
    with is refused naming both counts (not a seed that looks like another number)."""
    import json
    out = tmp_path / "o"
    assert run([drl_train, "--problem", "mcar3d", "--scheme", "crl5", "--runs", 3, "--episodes",
                3, "--stop-after", 1, "--quiet", "--out", out]).returncode == 0
    m = json.loads((out / "manifest.json").read_text())
    m["command"][m["command"].index("--runs") + 1] = "5"
    (out / "manifest.json").write_text(json.dumps(m))
    r = run([drl_train, "--resume", out])
    assert r.returncode == 1
    assert "its runs are of an experiment of 3 runs, the manifest's command says 5" in r.stderr


def test_eval_of_a_one_run_experiment_takes_select_episodes(drl_train, tmp_path):
    """drl-eval --experiment with --select-episodes serves experiments of any size: with one
    run there is nothing to choose, said so, and the run is scored."""
    out = tmp_path / "o"
    assert run([drl_train, "--problem", "mcar3d", "--scheme", "crl5", "--runs", 1, "--episodes",
                2, "--quiet", "--out", out]).returncode == 0
    r = run([program("drl-eval"), "--problem", "mcar3d", "--experiment", out, "--select-episodes",
             5, "--episodes", 2, "--quiet"])
    assert r.returncode == 0, r.stderr
    assert "one run, so no choice: --select-episodes unused" in r.stderr
    assert "crl5-run00.qtab" in r.stdout
