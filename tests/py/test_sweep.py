"""drl-sweep: spec errors naming the key, a small grid, resume after a kill, failed
points, and the hill climb's moves against a hand-traced search."""
import csv
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from conftest import BUILD, ROOT, run, tool

SWEEP = tool("drl-sweep")
ENV = dict(os.environ, DRL_BUILD=str(BUILD))

GRID = """
[sweep]
problem = "mcar3d"
schemes = ["drl", "crl5"]
runs = 1
episodes = 3
seed = 1

[grid]
alpha = [0.1, 0.3]
lambda = [0.9, 0.95]
"""


def sweep(*args):
    return subprocess.run([sys.executable, SWEEP, *map(str, args)], capture_output=True,
                          text=True, env=ENV)


@pytest.mark.parametrize("text, message", [
    ("[sweep]\nproblem='mcar3d'\nschemes=['drl']\nruns=1\nepisodes=2\n[grid]\nfrobnicate=[1]\n",
     "grid.frobnicate = 1: drl-train has no option --frobnicate for problem mcar3d"),
    ("[sweep]\nproblem='mcar3d'\nschemes=['drl']\nruns=1\nepisodes=2\n[grid]\nnoise=['on']\n",
     "grid.noise = 'on': drl-train has no option --noise for problem mcar3d"),
    ("[sweep]\nproblem='mcar3d'\nschemes=['drl']\nruns=1\nepisodes=2\n[grid]\nalpha=[]\n",
     "grid.alpha: empty list"),
    ("[sweep]\nproblem='mcar3d'\nschemes=['drl']\nruns=1\nepisodes=2\n[grid]\n",
     "grid: missing or empty"),
    ("[sweep]\nproblem='mcar3d'\nschemes=['drl']\nruns='many'\nepisodes=2\n[grid]\nalpha=[0.1]\n",
     "sweep.runs: wants an integer"),
    ("[sweep]\nproblem='mcar3d'\nschemes='drl'\nruns=1\nepisodes=2\n[grid]\nalpha=[0.1]\n",
     "sweep.schemes: wants a non-empty list"),
    ("[sweep]\nproblem='mcar3d'\nschemes=['drl']\nruns=1\nepisodes=2\nspeed=3\n[grid]\nalpha=[0.1]\n",
     "sweep.speed: unknown key"),
    ("[sweep]\nproblem='mcar3d'\nschemes=['drl']\nruns=1\nepisodes=2\n[grid]\nalpha=0.1\n",
     "grid.alpha: wants a list"),
    ("[sweep]\nproblem='mcar3d'\nschemes=['drl']\nruns=1\nepisodes=2\n[grid]\nalpha=[12]\n",
     "grid.alpha = 12: --alpha 12: out of range; wants a number in [0, 10]"),
    ("[sweep]\nproblem='mcar3d'\nschemes=['drl']\nruns=1\nepisodes=2\n[grid]\nseed=[1, 2]\n",
     "'seed' is not a parameter to sweep"),
    ("[sweep]\nproblem='mcar3d'\nschemes=['crl7']\nruns=1\nepisodes=2\n[grid]\nalpha=[0.1]\n",
     "sweep.schemes = 'crl7'"),
    ("[hillclimb]\nproblem='mcar3d'\nscheme='drl'\nruns=1\nepisodes=2\nobjective='speed'\n"
     "[[param]]\nname='alpha'\nstart=0.1\nstep=0.1\nmin=0.1\nmax=0.5\n",
     "hillclimb.objective: 'speed' is not one of"),
    ("[hillclimb]\nproblem='mcar3d'\nscheme='drl'\nruns=1\nepisodes=2\n"
     "[[param]]\nname='alpha'\nstart=0.9\nstep=0.1\nmin=0.1\nmax=0.5\n",
     "param[0] (alpha).start: 0.9 outside [min, max]"),
    ("[hillclimb]\nproblem='mcar3d'\nscheme='drl'\nruns=1\nepisodes=2\n"
     "[[param]]\nname='alpha'\nstart=0.1\nstep=0\nmin=0.1\nmax=0.5\n",
     "param[0] (alpha).step: wants a positive step"),
    ("[hillclimb]\nproblem='mcar3d'\nscheme='drl'\nruns=1\nepisodes=2\npeaks=0\n"
     "[[param]]\nname='alpha'\nstart=0.1\nstep=0.1\nmin=0.1\nmax=0.5\n",
     "hillclimb.peaks: wants an integer >= 1"),
    ("[hillclimb]\nproblem='mcar3d'\nscheme='drl'\nruns=1\nepisodes=2\npairs=-1\n"
     "[[param]]\nname='alpha'\nstart=0.1\nstep=0.1\nmin=0.1\nmax=0.5\n",
     "hillclimb.pairs: wants an integer >= 0"),
    ("[sweep\nproblem=", "not valid TOML"),
    (GRID.replace("seed = 1", "seed = 100000000000000000000000"),
     "sweep.seed: wants an integer in 0..2^64-1"),
    (GRID.replace("seed = 1", "seeds = [1, 18446744073709551616]"),
     "sweep.seeds: wants a non-empty list of integers in 0..2^64-1"),
])
def test_spec_errors_name_the_key(tmp_path, text, message):
    spec = tmp_path / "s.toml"
    spec.write_text(text)
    mode = "hillclimb" if "[hillclimb]" in text else "run"
    r = sweep(mode, spec, "--out", tmp_path / "o")
    assert r.returncode == 2, r.stdout + r.stderr
    assert message in r.stderr
    assert not (tmp_path / "o").exists()


def test_help_does_no_work(tmp_path):
    r = subprocess.run([sys.executable, SWEEP, "run", "--help"], capture_output=True, text=True,
                       env=ENV, cwd=tmp_path)
    assert r.returncode == 0 and "--backend" in r.stdout and not list(tmp_path.iterdir())


def read_results(path):
    rows = list(csv.DictReader(open(path)))
    for r in rows:
        r.pop("wall_s")
    return rows


def test_grid_results_and_resume_after_kill(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text(GRID)
    out = tmp_path / "o"
    # one evaluation at a time, killed once two have finished
    p = subprocess.Popen([sys.executable, SWEEP, "run", spec, "--out", out, "--jobs", "1"],
                         env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            done = [m for m in out.glob("experiments/*/*/seed1/manifest.json")
                    if json.loads(m.read_text()).get("status") == "complete"]
            if len(done) >= 2 or p.poll() is not None:
                break
            time.sleep(0.05)
    finally:
        os.killpg(p.pid, signal.SIGKILL)  # drl-sweep and the drl-train it started
        p.wait()
    stamps = {m: m.stat().st_mtime_ns for m in done}
    assert len(stamps) >= 2 and not (out / "results.csv").exists()
    r = sweep("run", spec, "--out", out)
    assert r.returncode == 0, r.stderr
    assert f"reusing {len(stamps)} of 8 evaluations finished before" in r.stderr \
        or len(stamps) == 8
    assert all(m.stat().st_mtime_ns == t for m, t in stamps.items())  # not recomputed
    rows = read_results(out / "results.csv")
    assert [(r["scheme"], r["alpha"], r["lambda"]) for r in rows] == [
        (s, a, l) for s in ("drl", "crl5") for a in ("0.1", "0.3") for l in ("0.9", "0.95")]
    assert all(r["status"] == "ok" and r["runs"] == "1" for r in rows)
    # each row is that point's own experiment: the manifest says the same final performance
    m = json.loads((out / "experiments/drl/alpha_0.3__lambda_0.9/seed1/manifest.json")
                   .read_text())
    assert m["config"]["alpha"] == 0.3 and m["config"]["lambda"] == 0.9
    row = next(r for r in rows if r["scheme"] == "drl" and r["alpha"] == "0.3"
               and r["lambda"] == "0.9")
    assert float(row["final_index"]) == pytest.approx(m["summary"]["final_index"], abs=1e-5)
    for f in ("sensitivity-alpha.png", "sensitivity-lambda.png", "heatmap-alpha-lambda.png"):
        assert (out / f).read_bytes()[:4] == b"\x89PNG"
    # a third run recomputes nothing and writes the same results
    r = sweep("run", spec, "--out", out)
    assert "reusing 8 of 8 evaluations finished before" in r.stderr and "; 0 to run" in r.stderr
    assert read_results(out / "results.csv") == rows


def test_failed_point_reported_then_retried(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text(GRID.replace('schemes = ["drl", "crl5"]', 'schemes = ["drl"]')
                    .replace("lambda = [0.9, 0.95]", "lambda = [0.9]"))
    out = tmp_path / "o"
    blocker = out / "experiments/drl/alpha_0.3__lambda_0.9/seed1"
    blocker.parent.mkdir(parents=True)
    blocker.write_text("a file where the experiment folder goes")
    r = sweep("run", spec, "--out", out)
    assert r.returncode == 1 and "1 evaluation(s) failed: drl/alpha_0.3__lambda_0.9/seed1" \
        in r.stderr
    rows = read_results(out / "results.csv")
    assert [r["status"] for r in rows] == ["ok", "failed"]
    r = sweep("run", spec, "--out", out)
    assert r.returncode == 1 and "not retried (give --retry-failed)" in r.stderr
    blocker.unlink()
    r = sweep("run", spec, "--out", out, "--retry-failed")
    assert r.returncode == 0, r.stderr
    assert "reusing 1 of 2 evaluations finished before" in r.stderr
    assert [r["status"] for r in read_results(out / "results.csv")] == ["ok", "ok"]


def test_progress_lines_without_a_terminal(tmp_path):
    spec = tmp_path / "s.toml"
    spec.write_text(GRID)
    r = subprocess.run([sys.executable, SWEEP, "run", spec, "--out", tmp_path / "o", "--jobs",
                        "1"], capture_output=True, text=True,
                       env=dict(ENV, DRL_PROGRESS_S="0.01"))
    assert r.returncode == 0, r.stderr
    lines = [l for l in r.stderr.splitlines() if "evaluations done" in l]
    assert len(lines) >= 2 and "\r" not in r.stderr
    counts = [int(l.split(": ")[2].split(" of ")[0]) for l in lines]
    assert counts == sorted(counts) and counts[-1] == 8
    assert lines[-1].startswith("drl-sweep: run: 8 of 8 evaluations done (0 running, 0 failed)")
    assert any("ETA" in l for l in lines[:-1] if " 0 of " not in l) or counts[0] == 8
    bad = subprocess.run([sys.executable, SWEEP, "run", spec, "--out", tmp_path / "p"],
                         capture_output=True, text=True, env=dict(ENV, DRL_PROGRESS_S="soon"))
    assert bad.returncode != 0 and "DRL_PROGRESS_S='soon'" in bad.stderr
    assert "Traceback" not in bad.stderr


@pytest.mark.parametrize("how", ["ctrl-c", "sigterm"])
def test_ctrl_c_marks_nothing_failed_and_a_rerun_finishes(tmp_path, how):
    """ctrl-c: SIGINT to the sweep's process group, as a terminal sends it; sigterm: a kill of
    the driver alone (a batch system's, a script's), handled as a Ctrl-C. Either way its
    drl-train processes stop with it, nothing is marked failed, and a rerun finishes."""
    spec = tmp_path / "s.toml"
    spec.write_text(GRID.replace("runs = 1", "runs = 2").replace("episodes = 3",
                                                                  "episodes = 150"))
    # On a loaded machine the watcher below can be starved until the whole sweep is over (or
    # its signal lands while the driver is already exiting); then there was nothing to
    # interrupt, and the attempt is made again in a fresh folder.
    for attempt in range(4):
        out = tmp_path / f"o{attempt}"
        p = subprocess.Popen([sys.executable, SWEEP, "run", spec, "--out", out, "--jobs", "2"],
                             env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             start_new_session=True)
        deadline = time.monotonic() + 60
        while (time.monotonic() < deadline and p.poll() is None
               and len(list(out.glob("logs/*.out"))) < 2):
            time.sleep(0.02)
        if p.poll() is None:
            if how == "ctrl-c":
                os.killpg(p.pid, signal.SIGINT)  # the sweep and its drl-trains
            else:
                p.send_signal(signal.SIGTERM)  # the driver only
        _, err = p.communicate(timeout=60)
        if not (p.returncode == 0 and "8 of 8 evaluations done (0 running" in err):
            break
    else:
        pytest.fail("the sweep finished four times before it could be interrupted")
    if how == "ctrl-c":
        assert p.returncode == 130, err
        assert "interrupted" in err and "Traceback" not in err
    else:
        assert p.returncode == 128 + signal.SIGTERM, err
        assert "stopped by SIGTERM" in err and "Traceback" not in err
    assert not list(out.glob("experiments/**/*.failed"))
    left = subprocess.run(["pgrep", "-f", str(out)], capture_output=True, text=True)
    assert left.stdout == ""  # its drl-train processes were stopped with it
    r = sweep("run", spec, "--out", out)
    assert r.returncode == 0, r.stderr
    assert "not retried" not in r.stderr
    assert all(row["status"] == "ok" for row in read_results(out / "results.csv"))


@pytest.mark.parametrize("peaks,pairs", [(None, 0), (3, 0), (1, 1)])
def test_hillclimb_follows_the_authors_moves(tmp_path, peaks, pairs):
    spec = tmp_path / "h.toml"
    extra = ("" if peaks is None else f"peaks = {peaks}\n") + (f"pairs = {pairs}\n" if pairs else "")
    spec.write_text(extra.join(["""
[hillclimb]
problem = "mcar3d"
scheme = "drl"
runs = 1
episodes = 2
seed = 1
objective = "final_index"
""", """
[[param]]
name = "alpha"
start = 0.5
step = 0.1
min = 0.1
max = 0.9

[[param]]
name = "epsilon"
start = 0.0
step = 0.1
min = 0.0
max = 0.2
"""]))
    out = tmp_path / "o"
    r = sweep("hillclimb", spec, "--out", out)
    assert r.returncode == 0, r.stderr
    pts = list(csv.DictReader(open(out / "points.csv")))
    score = {(float(p["alpha"]), float(p["epsilon"])): float(p["score"]) for p in pts}
    # Every point evaluated once.
    assert len(score) == len(pts)
    # Replay the search on the evaluated values: probes +-1 .. +-peaks steps (the authors' 2
    # unless given) clipped to the bounds, move to the best probe if it beats the current point
    # and probe the same parameter again, else the next parameter; stop after a sweep without
    # improvement.
    steps = [d for d in range(-(peaks or 2), (peaks or 2) + 1) if d]
    grid = {0: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9], 1: [0.0, 0.1, 0.2]}
    c = (0.5, 0.0)
    expected = {c}
    while True:
        before = score[c]
        for j in (0, 1):
            while True:
                i = grid[j].index(c[j])
                probes = []
                for d in steps:
                    v = grid[j][min(max(i + d, 0), len(grid[j]) - 1)]
                    q = (v, c[1]) if j == 0 else (c[0], v)
                    if q != c and q not in probes:
                        probes.append(q)
                expected |= set(probes)
                b = max(probes, key=lambda q: score[q])
                if score[b] > score[c]:
                    c = b
                else:
                    break
        if not score[c] > before and pairs:
            # pairs = N: then every move of both parameters by +-1 .. +-N steps each
            i0, i1 = grid[0].index(c[0]), grid[1].index(c[1])
            around = [d for d in range(-pairs, pairs + 1) if d]
            probes = [(grid[0][min(max(i0 + a, 0), 8)], grid[1][min(max(i1 + b, 0), 2)])
                      for a in around for b in around]
            probes = [q for n, q in enumerate(probes) if q != c and q not in probes[:n]]
            expected |= set(probes)
            b = max(probes, key=lambda q: score[q])
            if score[b] > score[c]:
                c = b
        if not score[c] > before:
            break
    assert set(score) == expected
    summary = json.loads((out / "hillclimb.json").read_text())
    assert (summary["best"]["alpha"], summary["best"]["epsilon"]) == c
    assert summary["evaluations"] == len(expected)
    # resume: a rerun evaluates nothing new
    before = {p: p.stat().st_mtime_ns for p in out.glob("experiments/*/*/*/manifest.json")}
    r = sweep("hillclimb", spec, "--out", out)
    assert r.returncode == 0
    assert {p: p.stat().st_mtime_ns for p in out.glob("experiments/*/*/*/manifest.json")} \
        == before


def test_an_interrupted_evaluation_stops_the_sweep_and_is_not_failed(tmp_path):
    """An evaluation whose drl-train ends by SIGINT (exit 130) while the driver did not get it
    (a driver started in the background ignores SIGINT) stops the sweep as a Ctrl-C would: exit
    130, nothing marked failed, and a rerun with a working drl-train finishes it."""
    import os
    real = BUILD / "bin" / "drl-train"
    fake = tmp_path / "build" / "bin"
    fake.mkdir(parents=True)
    (fake / "drl-train").write_text(
        "#!/bin/sh\n"
        "case \" $* \" in *' --max-steps 1 '*) exec " + str(real) + " \"$@\" ;; esac\n"
        "exit 130\n")  # the option checks pass; every evaluation is 'interrupted'
    os.chmod(fake / "drl-train", 0o755)
    spec = tmp_path / "s.toml"
    spec.write_text(GRID)
    r = subprocess.run([sys.executable, SWEEP, "run", spec, "--out", tmp_path / "o"],
                       capture_output=True, text=True,
                       env=dict(ENV, DRL_BUILD=str(tmp_path / "build")))
    assert r.returncode == 130, r.stderr
    assert "interrupted" in r.stderr and "evaluation(s) failed" not in r.stderr
    assert not list((tmp_path / "o").rglob("*.failed*"))
    r = sweep("run", spec, "--out", tmp_path / "o")
    assert r.returncode == 0, r.stderr
    assert len(read_results(tmp_path / "o" / "results.csv")) == 8
