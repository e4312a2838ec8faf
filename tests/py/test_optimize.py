"""drl-sweep optimize: spec errors naming the key, a tiny study whose rows are its trials' own
experiments, the same trials for the same sampler seed, and a killed study resumed without
redoing what finished."""
import csv
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

from conftest import BUILD, ROOT, tool

SWEEP = tool("drl-sweep")
ENV = dict(os.environ, DRL_BUILD=str(BUILD))

SPEC = """
[optimize]
problem = "mcar3d"
scheme = "drl"
runs = 1
episodes = 4
seeds = [1]
trials = {trials}
parallel = {parallel}
sampler = "{sampler}"
sampler_seed = 3
final_top = 2
final_seeds = [7, 8]
final_runs = 1

[[param]]
name = "alpha"
low = 0.05
high = 0.5
log = true

[[param]]
name = "lambda"
type = "choice"
choices = [0.9, 0.95]
"""


def spec_file(tmp_path, trials=4, parallel=2, sampler="tpe", name="s.toml"):
    p = tmp_path / name
    p.write_text(SPEC.format(trials=trials, parallel=parallel, sampler=sampler))
    return p


def optimize(*args):
    return subprocess.run([sys.executable, SWEEP, "optimize", *map(str, args)],
                          capture_output=True, text=True, env=ENV)


def rows(out):
    rs = list(csv.DictReader(open(out / "results.csv")))
    for r in rs:
        r.pop("wall_s")
    return rs


HEAD = "[optimize]\nproblem='mcar3d'\nscheme='drl'\nruns=1\nepisodes=2\ntrials=2\n"
PARAM = "[[param]]\nname='alpha'\nlow=0.1\nhigh=0.5\n"


@pytest.mark.parametrize("text, message", [
    (HEAD.replace("trials=2\n", "") + PARAM, "optimize.trials: missing"),
    (HEAD + "sampler='grid'\n" + PARAM, "optimize.sampler: 'grid' is not one of tpe, cmaes"),
    (HEAD + "parallel=0\n" + PARAM, "optimize.parallel: wants an integer >= 1"),
    (HEAD + "objective='speed'\n" + PARAM, "optimize.objective: 'speed' is not one of"),
    (HEAD + "budget=3\n" + PARAM, "optimize.budget: unknown key"),
    (HEAD, "param: missing [[param]] entries"),
    (HEAD + "[[param]]\nname='alpha'\nlow=0.5\nhigh=0.1\n", "param[0] (alpha).high: wants high > low"),
    (HEAD + "[[param]]\nname='alpha'\nlow=0\nhigh=0.5\nlog=true\n",
     "param[0] (alpha).low: wants low > 0 for log = true"),
    (HEAD + "[[param]]\nname='alpha'\nlow=0.1\nhigh=12\n",
     "param.alpha = 12: --alpha 12: out of range"),
    (HEAD + "[[param]]\nname='frob'\nlow=0.1\nhigh=1\n",
     "param.frob = 0.1: drl-train has no option --frob"),
    (HEAD + "[[param]]\nname='lambda'\ntype='choice'\nchoices=[]\n",
     "param[0] (lambda).choices: wants a non-empty list"),
    (HEAD + "[[param]]\nname='alpha'\ntype='real'\nlow=0.1\nhigh=0.5\n",
     "param[0] (alpha).type: 'real' is not one of float, int, choice"),
    (HEAD + PARAM + PARAM, "param[1] (alpha).name: 'alpha' given twice"),
    (HEAD + "seeds=[1, 2]\nfinal_seeds=[2, 9]\n" + PARAM,
     "optimize.final_seeds: 2 also in optimize.seeds"),
    (HEAD + "final_top=-1\n" + PARAM, "optimize.final_top: wants an integer >= 0"),
    (HEAD + "validation_seeds=[1, 5]\n" + PARAM,
     "optimize.validation_seeds: 1 also in the search's seeds"),
    (HEAD + "validation_seeds=[1002]\n" + PARAM,
     "optimize.validation_seeds: 1002 also in the final seeds"),
    (HEAD + "validation_seeds=[]\n" + PARAM,
     "optimize.validation_seeds: wants a non-empty list"),
    (HEAD + "eval_episodes=10\n" + PARAM,
     'optimize.eval_episodes: only with objective = "best_policy"'),
    (HEAD.replace("mcar3d", "dribbling") + "objective='best_policy'\n" + PARAM,
     "optimize.objective: best_policy needs drl-eval, which knows ballpush, mcar3d"),
    (HEAD + "objective='best_policy'\nselect_episodes=0\n" + PARAM,
     "optimize.select_episodes: wants an integer in 1..100000000"),
    (HEAD + PARAM + "start=0.7\n", "param[0] (alpha).start: 0.7 is not a number in [low, high]"),
    (HEAD + "options={features='hexagons'}\n" + PARAM, "optimize.options: --features"),
    (HEAD + "options={runs=3}\n" + PARAM, "optimize.options.runs: not an option to fix here"),
    (HEAD + "options={features=true}\n" + PARAM,
     "optimize.options.features: wants a number or a string"),
    # drl-sweep runs drl-train with these itself: neither swept nor fixed by a spec
    (HEAD + "[[param]]\nname='stop-after'\ntype='int'\nlow=1\nhigh=2\n",
     "'stop-after' is not a parameter to sweep (drl-sweep sets how each experiment runs"),
    (HEAD + "options={stop-after=1}\n" + PARAM, "optimize.options.stop-after: not an option"),
    (HEAD + "options={'--alpha'=0.2}\n" + PARAM, "optimize.options.--alpha: names go without"),
    (HEAD + "options={alpha=0.2}\n" + PARAM,
     "'alpha' is also in the spec's options table: a parameter is either swept or held fixed"),
    (HEAD + "[[param]]\nname=''\nlow=0.1\nhigh=0.5\n", "'' is not a drl-train option name"),
    (HEAD + "options='x'\n" + PARAM, 'e.g. options = { features = "tiles" }'),
    # each alone is an option of this problem; together they exclude each other
    (HEAD + "[[param]]\nname='explore'\ntype='choice'\nchoices=['softmax']\n" + PARAM.replace(
        "alpha", "epsilon"), "param (explore = 'softmax', epsilon = 0.1, together): option "
     "--epsilon does not apply"),
    # a parameter that needs the fixed options is checked with them (without: refused)
    (HEAD + "[[param]]\nname='tilings'\ntype='int'\nlow=2\nhigh=8\n",
     "param.tilings = 2: --tilings does not apply to --features gauss"),
])
def test_spec_errors_name_the_key(tmp_path, text, message):
    spec = tmp_path / "s.toml"
    spec.write_text(text)
    r = optimize(spec, "--out", tmp_path / "o")
    assert r.returncode == 2, r.stdout + r.stderr
    assert message in r.stderr
    assert not (tmp_path / "o").exists()


def test_tiny_study_and_same_trials_for_the_same_seed(tmp_path):
    spec = spec_file(tmp_path)
    a, b = tmp_path / "a", tmp_path / "b"
    r = optimize(spec, "--out", a, "--jobs", "2")
    assert r.returncode == 0, r.stderr
    ra = rows(a)
    assert [r["trial"] for r in ra] == ["0", "1", "2", "3"]
    assert all(r["state"] == "COMPLETE" for r in ra)
    for r in ra:
        assert 0.05 <= float(r["alpha"]) <= 0.5 and r["lambda"] in ("0.9", "0.95")
        # each row is its trial's own experiment: the manifest has the same point and result
        m = json.loads((a / f"trials/trial_{int(r['trial']):04d}/seed1/manifest.json")
                       .read_text())
        assert m["config"]["alpha"] == pytest.approx(float(r["alpha"]), rel=1e-9)
        assert m["config"]["lambda"] == float(r["lambda"])
        assert float(r["final_index"]) == pytest.approx(m["summary"]["final_index"], abs=1e-5)
        assert float(r["score"]) == pytest.approx(float(r["final_index"]))
    best = json.loads((a / "best.json").read_text())
    top = max(ra, key=lambda r: (float(r["score"]), -int(r["trial"])))
    assert best["best_trial"] == int(top["trial"]) and best["trials"] == 4
    assert best["env_steps"] == sum(int(r["env_steps"]) for r in ra)
    # the honest final numbers: the two best distinct trials again on seeds 7 and 8
    fin = list(csv.DictReader(open(a / "final.csv")))
    ranked = sorted(ra, key=lambda r: (-float(r["score"]), int(r["trial"])))
    distinct = []
    for r in ranked:
        if (r["alpha"], r["lambda"]) not in [(d["alpha"], d["lambda"]) for d in distinct]:
            distinct.append(r)
    assert [f["trial"] for f in fin] == [d["trial"] for d in distinct[:2]]
    for f in fin:
        assert f["status"] == "ok" and f["fresh_seeds"] == "7 8" and f["runs"] == "2"  # 2 x 1
        m7 = json.loads((a / f"final/trial_{int(f['trial']):04d}/seed7/manifest.json").read_text())
        assert m7["config"]["alpha"] == pytest.approx(float(f["alpha"]), rel=1e-9)
        lo, hi = json.loads(f["fresh_iqm_ci95"])
        assert lo <= float(f["fresh_iqm"]) <= hi
    assert len(best["final"]) == 2 and best["cpu_s"] > 0
    for f in ("history.png", "importance.png"):
        assert (a / f).read_bytes()[:4] == b"\x89PNG"
    assert (a / "study.journal").stat().st_size > 0
    # the same spec (same sampler seed) elsewhere, one evaluation at a time: the same trials
    r = optimize(spec, "--out", b, "--jobs", "1")
    assert r.returncode == 0, r.stderr
    assert rows(b) == ra
    # rerun in place: nothing to do, the same results
    r = optimize(spec, "--out", a)
    assert r.returncode == 0 and "resuming" in r.stderr and rows(a) == ra
    # another spec into the same folder is refused
    r = optimize(spec_file(tmp_path, sampler="random", name="r.toml"), "--out", a)
    assert r.returncode == 2 and "holds a study of another spec" in r.stderr


def test_validation_seeds_pick_the_best_there_and_report_it_on_the_final_seeds(tmp_path):
    """validation_seeds: the best final_top trials are trained on them first, the pick is the
    best there (recomputed here from validation.csv), and final.csv lists the same points
    on the final seeds in that order, each with its validation score."""
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC.format(trials=4, parallel=2, sampler="random")
                    .replace("final_top = 2", "final_top = 3\nvalidation_seeds = [11, 12]"))
    out = tmp_path / "o"
    r = optimize(spec, "--out", out, "--jobs", "2")
    assert r.returncode == 0, r.stderr
    val = list(csv.DictReader(open(out / "validation.csv")))
    fin = list(csv.DictReader(open(out / "final.csv")))
    assert len(val) == 3 and all(v["status"] == "ok" and v["fresh_seeds"] == "11 12" for v in val)
    for v in val:  # the validation runs are the point's own experiments on seeds 11 and 12
        ms = [json.loads((out / f"validation/trial_{int(v['trial']):04d}/seed{sd}/manifest.json")
                         .read_text()) for sd in (11, 12)]
        assert all(m["config"]["alpha"] == pytest.approx(float(v["alpha"]), rel=1e-9) for m in ms)
        assert float(v["fresh_score"]) == pytest.approx(
            sum(m["summary"]["final_index"] for m in ms) / 2, abs=1e-4)
    order = sorted(val, key=lambda v: -float(v["fresh_score"]))
    assert [f["trial"] for f in fin] == [v["trial"] for v in order]
    for f, v in zip(fin, order):
        assert f["fresh_seeds"] == "7 8"
        assert float(f["validation_score"]) == pytest.approx(float(v["fresh_score"]))
    best = json.loads((out / "best.json").read_text())
    assert best["final"][0]["trial"] == int(order[0]["trial"])


def test_best_policy_objective_scores_each_trial_by_drl_eval_of_its_runs(tmp_path):
    """objective = "best_policy" (ball pushing): each evaluation's drl-train is followed by
    drl-eval --experiment over its runs; the trial's score is the best policy's greedy % goals
    from that evaluation's own summary (mean over the seeds), and a rerun finds every
    evaluation finished."""
    spec = tmp_path / "s.toml"
    spec.write_text("[optimize]\nproblem='ballpush'\nscheme='drl'\nruns=2\nepisodes=3\n"
                    "seeds=[1, 2]\ntrials=2\nparallel=2\nsampler='random'\n"
                    "objective='best_policy'\neval_episodes=6\nselect_episodes=2\n"
                    "final_top=1\nfinal_seeds=[7]\nfinal_runs=2\n" + PARAM)
    out = tmp_path / "o"
    r = optimize(spec, "--out", out, "--jobs", "2")
    assert r.returncode == 0, r.stderr
    for row in rows(out):
        pct = []
        for seed in (1, 2):
            js = json.loads((out / f"trials/trial_{int(row['trial']):04d}/seed{seed}/"
                             "best-policy.json").read_text())
            assert js["candidates"] == 2 and js["episodes"] == 6 and js["select_episodes"] == 2
            assert js["percent"] == pytest.approx(100.0 * js["goals"] / 6)
            pct.append(js["percent"])
        assert float(row["score"]) == pytest.approx(sum(pct) / 2, abs=1e-3)
        assert float(row["best_policy"]) == pytest.approx(sum(pct) / 2, abs=1e-3)
    fin = list(csv.DictReader(open(out / "final.csv")))
    js = json.loads((out / f"final/trial_{int(fin[0]['trial']):04d}/seed7/best-policy.json")
                    .read_text())
    assert float(fin[0]["fresh_score"]) == pytest.approx(js["percent"], abs=1e-3)
    r = optimize(spec, "--out", out)
    assert r.returncode == 0 and "2 trial(s) finished, 0 to finish" in r.stderr, r.stderr
    assert "reusing 1 of 1 evaluations" in r.stderr and "0 to run" in r.stderr
    # a trained evaluation whose drl-eval is missing: only the drl-eval runs again
    fdir = out / f"final/trial_{int(fin[0]['trial']):04d}/seed7"
    before = (fdir / "manifest.json").stat().st_mtime_ns
    (fdir / "best-policy.json").unlink()
    r = optimize(spec, "--out", out)
    assert r.returncode == 0 and "final: 1 of 1 evaluations done" in r.stderr, r.stderr
    assert json.loads((fdir / "best-policy.json").read_text())["percent"] == js["percent"]
    assert (fdir / "manifest.json").stat().st_mtime_ns == before


def test_fixed_options_reach_every_trial_and_the_final(tmp_path):
    """options = { features = "tiles" }: every trial's and every re-evaluation's drl-train
    runs with it, so a parameter of the tile coding (tilings) can be searched."""
    spec = tmp_path / "s.toml"
    spec.write_text(HEAD + "options={features='tiles', tile-width=2.5}\nfinal_top=1\n"
                    "final_seeds=[5]\nfinal_runs=1\n"
                    "[[param]]\nname='tilings'\ntype='int'\nlow=2\nhigh=6\n")
    out = tmp_path / "o"
    r = optimize(spec, "--out", out)
    assert r.returncode == 0, r.stderr
    rs = rows(out)
    assert len(rs) == 2
    mans = [json.loads(p.read_text()) for p in out.glob("trials/*/seed1/manifest.json")]
    mans += [json.loads(p.read_text()) for p in out.glob("final/*/seed5/manifest.json")]
    assert len(mans) == 3
    for m in mans:
        c = m["config"]
        assert c["features"] == "tiles" and c["tile_width"] == 2.5, c
    assert sorted(m["config"]["tilings"] for m in mans[:2]) == \
        sorted(int(r["tilings"]) for r in rs)


def test_first_trial_at_the_start(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text(SPEC.format(trials=2, parallel=1, sampler="random")
                    .replace("log = true", "log = true\nstart = 0.45")
                    .replace("final_top = 2", "final_top = 0"))
    r = optimize(spec, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    rs = rows(tmp_path / "o")
    assert float(rs[0]["alpha"]) == 0.45 and float(rs[1]["alpha"]) != 0.45
    assert not (tmp_path / "o" / "final.csv").exists()


def test_killed_study_resumes_without_redoing_finished_trials(tmp_path):
    spec = spec_file(tmp_path, trials=5, parallel=1, sampler="random")
    out = tmp_path / "o"
    p = subprocess.Popen([sys.executable, SWEEP, "optimize", spec, "--out", out, "--jobs", "1"],
                         env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)

    def complete():
        return [m for m in out.glob("trials/*/seed1/manifest.json")
                if json.loads(m.read_text()).get("status") == "complete"]
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(complete()) < 2 and p.poll() is None:
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    done = complete()
    stamps = {m: m.stat().st_mtime_ns for m in done}
    assert len(stamps) >= 2
    if (out / "results.csv").exists():  # written after every batch: the trials told so far
        early = rows(out)
        finished = {str(int(m.parent.parent.name[len("trial_"):])) for m in done}
        assert early and all(r["state"] == "COMPLETE" for r in early)
        assert {r["trial"] for r in early} <= finished
        # best.json follows results.csv: a kill between the two leaves it a batch behind
        if (out / "best.json").exists():
            best = json.loads((out / "best.json").read_text())
            assert best["trials"] in (len(early), len(early) - 1) and best["trials_wanted"] == 5
            assert "final" not in best
    r = optimize(spec, "--out", out, "--jobs", "1")
    assert r.returncode == 0, r.stderr
    assert "resuming" in r.stderr
    assert all(m.stat().st_mtime_ns == t for m, t in stamps.items())  # not recomputed
    rs = rows(out)
    assert [r["trial"] for r in rs] == ["0", "1", "2", "3", "4"]
    assert all(r["state"] == "COMPLETE" for r in rs)
    assert len(list(out.glob("trials/*/seed1/manifest.json"))) == 5
    # the sampler went on from its saved state: the trials an uninterrupted study asks (a
    # sampler started again from its seed would ask trial 0's point again first)
    assert "sampler's saved state is not used" not in r.stderr
    r = optimize(spec, "--out", tmp_path / "u", "--jobs", "1")
    assert r.returncode == 0, r.stderr
    whole = rows(tmp_path / "u")
    assert [(x["alpha"], x["lambda"]) for x in rs] == [(x["alpha"], x["lambda"]) for x in whole]
    assert len({x["alpha"] for x in rs}) == 5


def test_resume_without_the_saved_sampler_state_asks_new_points(tmp_path):
    """A study from before the sampler's state was kept (or with that file lost) goes on with
    a sampler seeded from the trial count, says so, and does not ask its first points again."""
    spec = spec_file(tmp_path, trials=2, parallel=1, sampler="random")
    out = tmp_path / "o"
    r = optimize(spec, "--out", out, "--jobs", "1")
    assert r.returncode == 0, r.stderr
    (out / "sampler.pickle").unlink()
    more = tmp_path / "more.toml"
    # the same spec with more trials is another spec: grow the study through its spec.json
    js = json.loads((out / "spec.json").read_text())
    js["trials"] = 4
    (out / "spec.json").write_text(json.dumps(js, indent=1) + "\n")
    more.write_text(spec.read_text().replace("trials = 2", "trials = 4"))
    r = optimize(more, "--out", out, "--jobs", "1")
    assert r.returncode == 0, r.stderr
    assert "sampler's saved state is not used (there is none" in r.stderr
    alphas = [x["alpha"] for x in rows(out)]
    assert len(alphas) == 4 and len(set(alphas)) == 4


@pytest.mark.parametrize("damage, message", [
    ("spec", "spec.json: the study's spec cannot be read"),
    ("journal", "study.journal: not a readable Optuna journal"),
])
def test_damaged_study_files_are_refused_by_name(tmp_path, damage, message):
    spec = spec_file(tmp_path, trials=1, parallel=1, sampler="random")
    out = tmp_path / "o"
    r = optimize(spec, "--out", out, "--jobs", "1")
    assert r.returncode == 0, r.stderr
    if damage == "spec":
        (out / "spec.json").write_text("{")
    else:
        with open(out / "study.journal", "a") as f:
            f.write('{"op_code": 5, "worker_id"\n')  # a line cut short, then another
    before = (out / "results.csv").read_bytes()
    r = optimize(spec, "--out", out, "--jobs", "1")
    assert r.returncode == 1 and message in r.stderr and "Traceback" not in r.stderr
    assert (out / "results.csv").read_bytes() == before


@pytest.mark.skipif(os.environ.get("DRL_TEST_SLURM") != "1"
                    or not all(shutil.which(p) or os.path.exists(f"/usr/sbin/{p}")
                               for p in ("sbatch", "slurmctld", "slurmd", "munged")),
                    reason="Slurm tests run with make test-slurm (DRL_TEST_SLURM=1, Slurm "
                    "installed)")
def prune_spec(tmp_path, keep=50, name="p.toml"):
    text = SPEC.format(trials=8, parallel=2, sampler="tpe").replace(
        "runs = 1\n", "runs = 4\n").replace("final_top = 2", "final_top = 0")
    text = text.replace("[[param]]", "pruner = \"percentile\"\nprune_runs = 2\n"
                        f"prune_keep = {keep}\nprune_startup = 2\n\n[[param]]", 1)
    p = tmp_path / name
    p.write_text(text)
    return p


def test_pruner_scores_the_first_runs_and_trains_the_rest_only_where_kept(tmp_path):
    """pruner = "percentile": every trial's first prune_runs runs are trained first and their
    mean (from the experiment's own run records) is its intermediate value; a pruned trial's
    experiment stays stopped after those runs, a kept one is finished by --resume into the
    experiment an unpruned study trains for that point (same score); the cost counts both."""
    out = tmp_path / "p"
    r = optimize(prune_spec(tmp_path), "--out", out, "--jobs", "2")
    assert r.returncode == 0, r.stderr
    rs = list(csv.DictReader(open(out / "results.csv")))
    states = [x["state"] for x in rs]
    assert len(rs) == 8 and "PRUNED" in states and "COMPLETE" in states
    assert states[:2] == ["COMPLETE", "COMPLETE"]  # prune_startup: none of the first two
    steps = 0
    for x in rs:
        m = json.loads((out / f"trials/trial_{int(x['trial']):04d}/seed1/manifest.json")
                       .read_text())
        recs = sorted(m["run_results"], key=lambda e: e["run"])
        steps += sum(e["env_steps"] for e in recs)
        first = (recs[0]["final_index"] + recs[1]["final_index"]) / 2
        if x["state"] == "PRUNED":
            assert (m["status"], len(recs)) == ("stopped", 2)
            assert x["pruned_after_runs"] == "2"
            assert float(x["first_runs_score"]) == pytest.approx(first, abs=1e-9)
        else:
            assert (m["status"], len(recs)) == ("complete", 4)
            assert float(x["score"]) == pytest.approx(
                sum(e["final_index"] for e in recs) / 4, abs=1e-4)
    best = json.loads((out / "best.json").read_text())
    assert best["pruned"] == states.count("PRUNED") and best["failed"] == 0
    assert best["env_steps"] == steps
    # a kept trial is the experiment an unpruned study trains: train its point alone
    kept = next(x for x in rs[2:] if x["state"] == "COMPLETE") if "COMPLETE" in states[2:] \
        else rs[0]
    plain = tmp_path / "plain"
    cmd = json.loads((out / f"trials/trial_{int(kept['trial']):04d}/seed1/manifest.json")
                     .read_text())["command"]
    args = [a for a in cmd[1:]]
    i = args.index("--out")
    args[i + 1] = str(plain)
    args = [a for j, a in enumerate(args) if a != "--stop-after" and
            (j == 0 or args[j - 1] != "--stop-after")]
    r = subprocess.run([str(BUILD / "bin" / "drl-train"), *args], capture_output=True,
                       text=True)
    assert r.returncode == 0, r.stderr
    mp = json.loads((plain / "manifest.json").read_text())
    assert float(kept["score"]) == pytest.approx(mp["summary"]["final_index"], abs=1e-4)
    # rerun in place: nothing retrained, the same rows
    r = optimize(prune_spec(tmp_path), "--out", out)
    assert r.returncode == 0 and "resuming" in r.stderr
    assert list(csv.DictReader(open(out / "results.csv"))) == rs


@pytest.mark.parametrize("extra, message", [
    ("pruner='median'\n", "optimize.pruner: 'median' is not one of none, percentile"),
    ("prune_runs=1\n", 'optimize.prune_runs: only with pruner = "percentile"'),
    ("pruner='percentile'\nprune_runs=1\n", "optimize.pruner: needs runs >= 2"),
    ("pruner='percentile'\nprune_runs=2\nprune_startup=2\n",
     "optimize.prune_startup: wants an integer in 0..1 (the trials never pruned; trials = 2)"),
    ("pruner='percentile'\nprune_runs=2\nprune_keep=100\n",
     "optimize.prune_keep: wants a percentage"),
    ("pruner='percentile'\nprune_runs=2\nobjective='ttt_index'\n",
     "optimize.pruner: the objective ttt_index has no per-run value"),
    ("pruner='percentile'\nprune_keep=50\n",
     "optimize.prune_runs: wants an integer in 1..3 (fewer than runs = 4), got 5 (its "
     "default)"),
])
def test_pruner_spec_errors(tmp_path, extra, message):
    spec = tmp_path / "s.toml"
    runs = "runs=4\n" if "prune_runs=2" in extra or "prune_keep=50" in extra else "runs=1\n"
    spec.write_text(HEAD.replace("runs=1\n", runs) + extra + PARAM)
    r = optimize(spec, "--out", tmp_path / "o")
    assert r.returncode == 2, r.stdout + r.stderr
    assert message in r.stderr


def test_slurm_backend_gives_the_same_trials(tmp_path):
    if subprocess.run(["unshare", "--net", "true"], capture_output=True).returncode != 0:
        pytest.skip("no private network namespace here (needs root or user namespaces)")
    spec = spec_file(tmp_path)
    r = optimize(spec, "--out", tmp_path / "local", "--jobs", "2")
    assert r.returncode == 0, r.stderr
    script = f"""
set -u
ip link set lo up
export SLURM_LOCAL_DIR={tmp_path}/cluster
cd {ROOT}
tools/slurm-local.sh up || exit 10
eval "$(tools/slurm-local.sh env)"
{sys.executable} {SWEEP} optimize {spec} --backend slurm --time 00:10:00 --mem 400M \\
    --out {tmp_path}/slurm
echo "rc_ok=$?"
tools/slurm-local.sh down
"""
    r = subprocess.run(["unshare", "--net", "bash", "-c", script], capture_output=True,
                       text=True, env=ENV, timeout=600)
    assert "rc_ok=0" in r.stdout + r.stderr, r.stdout + r.stderr
    assert rows(tmp_path / "slurm") == rows(tmp_path / "local")
    # one job array per batch of `parallel` trials: two batches of two
    arrays = sorted((tmp_path / "slurm" / "slurm").glob("trials*/jobs.json"))
    assert [json.loads(a.read_text())["tasks"] for a in arrays] == [2, 2]


HILL = """
[hillclimb]
problem = "mcar3d"
scheme = "drl"
runs = 1
episodes = 3
seed = 1
objective = "final_index"

[[param]]
name = "alpha"
start = 0.3
step = 0.1
min = 0.1
max = 0.4
"""


def test_final_reevaluates_a_hill_climbs_best_points_on_fresh_seeds(tmp_path):
    spec = tmp_path / "h.toml"
    spec.write_text(HILL)
    out = tmp_path / "o"
    r = subprocess.run([sys.executable, SWEEP, "hillclimb", spec, "--out", out],
                       capture_output=True, text=True, env=ENV)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([sys.executable, SWEEP, "final", spec, "--out", out, "--top", "2",
                        "--final-seeds", "5", "6", "--final-runs", "2"],
                       capture_output=True, text=True, env=ENV)
    assert r.returncode == 0, r.stderr
    pts = sorted(csv.DictReader(open(out / "points.csv")),
                 key=lambda p: (-float(p["score"]), int(p["evaluation"])))
    fin = list(csv.DictReader(open(out / "final.csv")))
    assert [f["alpha"] for f in fin] == [p["alpha"] for p in pts[:2]]
    for f in fin:
        # the fresh result is the pooled mean of the two fresh experiments' own manifests
        ms = [json.loads((out / f"final/evaluation_{int(f['evaluation']):04d}/seed{s}/"
                          "manifest.json").read_text()) for s in (5, 6)]
        assert all(m["config"]["alpha"] == float(f["alpha"]) for m in ms)
        assert f["runs"] == "4"  # 2 fresh seeds x --final-runs 2
        assert [m["command"][m["command"].index("--seed") + 1] for m in ms] == ["5", "6"]
        assert float(f["fresh_final_index"]) == pytest.approx(
            sum(m["summary"]["final_index"] for m in ms) / 2, abs=1e-4)
    js = json.loads((out / "final.json").read_text())
    assert js["search_cost"]["evaluations"] == len(pts) and js["final_cost"]["evaluations"] == 4
    # seeds the search used are refused
    r = subprocess.run([sys.executable, SWEEP, "final", spec, "--out", out, "--final-seeds", "1"],
                       capture_output=True, text=True, env=ENV)
    assert r.returncode == 2 and "--final-seeds: 1 also in the search's seeds" in r.stderr
    # validated: the pick is the best of the two on seed 9, reported on seeds 5 and 6
    r = subprocess.run([sys.executable, SWEEP, "final", spec, "--out", out, "--top", "2",
                        "--final-seeds", "5", "6", "--final-runs", "2", "--validation-seeds",
                        "9"], capture_output=True, text=True, env=ENV)
    assert r.returncode == 0, r.stderr
    val = list(csv.DictReader(open(out / "validation.csv")))
    fin = list(csv.DictReader(open(out / "final.csv")))
    order = sorted(val, key=lambda v: -float(v["fresh_score"]))
    assert [f["alpha"] for f in fin] == [v["alpha"] for v in order]
    js = json.loads((out / "final.json").read_text())
    assert js["validation_seeds"] == [9] and js["validation_cost"]["evaluations"] == 2
    r = subprocess.run([sys.executable, SWEEP, "final", spec, "--out", out, "--final-seeds", "5",
                        "--validation-seeds", "5"], capture_output=True, text=True, env=ENV)
    assert r.returncode == 2 and "--validation-seeds: 5 also in the final seeds" in r.stderr


def test_tuning_report_compares_the_search_with_table2_on_its_fresh_seeds(tmp_path):
    """drl-tuning-report over a finished study (OUT/opt-drl, no climbs): Table 2's DRL point is
    trained on the study's final seeds with its final runs, and the verdict is the search's own
    best point, as re-evaluated, within one standard error of that or better, recomputed here
    from the two experiments' logs."""
    from decrl import logs
    spec = spec_file(tmp_path, trials=2, parallel=2)
    r = optimize(spec, "--out", tmp_path / "t" / "opt-drl")
    assert r.returncode == 0, r.stderr
    rep = subprocess.run([sys.executable, tool("drl-tuning-report"), tmp_path / "t",
                          "--episodes", "4", "--jobs", "1"],
                         capture_output=True, text=True, env=ENV)
    assert rep.returncode == 0, rep.stderr
    js = json.loads((tmp_path / "t" / "tuning.json").read_text())["optimize"]["drl"]
    t2 = [tmp_path / "t" / "final" / "drl-table2-fresh" / f"seed{s}" for s in (7, 8)]
    for f in t2:
        cmd = json.loads((f / "manifest.json").read_text())["command"]
        assert cmd[cmd.index("--alpha") + 1] == "0.2" and cmd[cmd.index("--lambda") + 1] == "0.95"
        assert cmd[cmd.index("--epsilon") + 1] == "0.06" and cmd[cmd.index("--runs") + 1] == "1"
    g = logs.load([str(f) for f in t2])[("mcar3d", "drl")]
    fin = g.paper_index[:, -4:].mean(axis=1)
    t2_mean, t2_se = fin.mean(), fin.std(ddof=1) / len(fin) ** 0.5
    best = json.loads((tmp_path / "t" / "opt-drl" / "best.json").read_text())
    first = best["final"][0]  # the search's own best, re-evaluated
    assert first["trial"] == best["best_trial"]
    assert js["picked"]["trial"] == best["best_trial"]
    assert abs(js["table2_fresh"]["final_index"] - t2_mean) < 1e-9
    assert js["within_one_se_or_better"] == bool(first["fresh_final_index"] >= t2_mean - t2_se)
    md = (tmp_path / "t" / "tuning.md").read_text()
    assert "Model-based search" in md and "| DRL | tpe (seed 3), 2 trials" in md


def test_the_shipped_study_specs_are_valid():
    """config/sweeps/*.toml (the studies the README reports) pass the spec checks, options and
    parameters asked of drl-train together."""
    from decrl import optimize as opt
    specs = sorted((ROOT / "config" / "sweeps").glob("*.toml"))
    assert specs
    for p in specs:
        spec = opt.load_spec(p)
        assert spec["options"]["features"] in ("tiles", "compact"), p


@pytest.mark.parametrize("text, message", [
    ("{", "hillclimb.json: not readable JSON; drl's climb left out"),
    ("{}", "hillclimb.json: not a finished climb's record (no best,"),
])
def test_tuning_report_leaves_out_a_damaged_climb_record(tmp_path, text, message):
    (tmp_path / "drl").mkdir()
    (tmp_path / "drl" / "hillclimb.json").write_text(text)
    r = subprocess.run([sys.executable, tool("drl-tuning-report"), tmp_path], env=ENV,
                       capture_output=True, text=True)
    assert r.returncode == 1 and message in r.stderr and "Traceback" not in r.stderr
    assert "no finished climb or search" in r.stderr


@pytest.mark.parametrize("args", [["--jobs", "0"], ["--runs", "0"], ["--episodes", "-1"],
                                  ["--seed", "-1"]])
def test_tuning_report_checks_its_numbers(tmp_path, args):
    r = subprocess.run([sys.executable, tool("drl-tuning-report"), tmp_path, *args], env=ENV,
                       capture_output=True, text=True)
    assert r.returncode == 2 and "out of range" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize("target", ["absolute", "relative"])
def test_a_killed_drivers_journal_lock_is_taken_over(tmp_path, target):
    """A driver killed while writing the journal leaves its lock (a symbolic link to the
    journal); the next one takes it over once it has stood DRL_SWEEP_LOCK_GRACE_S unchanged
    instead of waiting for ever, from an --out given relative or absolute."""
    spec = spec_file(tmp_path, trials=1, parallel=1, sampler="random")
    out = tmp_path / "o"
    r = optimize(spec, "--out", out, "--jobs", "1")
    assert r.returncode == 0, r.stderr
    # what a driver killed while writing leaves; "relative": an older drl-sweep's, whose link
    # (o/study.journal, read from the link's own folder) points nowhere
    os.symlink((out / "study.journal").resolve() if target == "absolute" else "o/study.journal",
               out / "study.journal.lock")
    more = tmp_path / "t2.toml"
    js = json.loads((out / "spec.json").read_text())
    js["trials"] = 2  # the same study, grown by a trial
    (out / "spec.json").write_text(json.dumps(js, indent=1) + "\n")
    more.write_text(spec.read_text().replace("trials = 1", "trials = 2"))
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, SWEEP, "optimize", more.name, "--out", "o", "--jobs",
                        "1"], capture_output=True, text=True, cwd=tmp_path, timeout=120,
                       env=dict(ENV, DRL_SWEEP_LOCK_GRACE_S="3"))
    assert r.returncode == 0, r.stderr
    if target == "absolute":
        assert time.monotonic() - t0 >= 3
    else:
        assert "a lock left by a killed driver (its link points nowhere): removed" in r.stderr
    assert [x["trial"] for x in rows(out)] == ["0", "1"]
    assert not (out / "study.journal.lock").exists()


def test_a_finished_trials_missing_folder_is_trained_again(tmp_path):
    """A finished study whose trial folder was deleted: the rerun trains that trial's
    experiment again (same seeds, same runs) instead of failing on the missing log, and its
    results.csv rows are what they were."""
    spec = spec_file(tmp_path, trials=3, parallel=1, sampler="random")
    out = tmp_path / "o"
    r = optimize(spec, "--out", out, "--jobs", "1")
    assert r.returncode == 0, r.stderr
    before = rows(out)
    shutil.rmtree(out / "trials" / "trial_0001")
    r = optimize(spec, "--out", out, "--jobs", "1")
    assert r.returncode == 0, r.stderr
    assert "1 experiment folder(s) of finished trials missing or incomplete (trial_0001/seed1)" \
        in r.stderr
    assert rows(out) == before
