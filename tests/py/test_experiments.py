"""Experiments as data: drl-train --out folders and their manifest, the configuration hash,
runs pooled by (configuration hash, seed, run), best-of-N from the manifest, tidy export and
the statistics the tables and figures use."""
import csv
import json
import math
import struct
import sys

import numpy as np
import pytest

from conftest import BIN, ROOT, run, start_mcar3d_training, stop_process, wait_until, tool
from decrl import logs as drl_logs
from decrl import stats as drl_stats

PLOT = tool("drl-plot")
LOGS = tool("drl-logs")


def train(drl_train, out, *extra, runs=2, episodes=6, seed=1, scheme="drl"):
    r = run([drl_train, "--problem", "mcar3d", "--scheme", scheme, "--runs", runs,
             "--episodes", episodes, "--seed", seed, "--quiet", "--out", out, *extra])
    assert r.returncode == 0, r.stderr
    return json.loads((out / "manifest.json").read_text())


def test_manifest_contents(drl_train, tmp_path):
    m = train(drl_train, tmp_path / "e", runs=3)
    assert sorted(p.name for p in (tmp_path / "e").iterdir()) == \
        ["manifest.json", "policies", "train.lcmlog"]
    assert m["format"] == "drl-experiment/1" and m["status"] == "complete"
    assert m["problem"] == "mcar3d" and m["scheme"] == "drl" and m["seed"] == 1
    assert m["command"][0].endswith("drl-train") and "--out" in m["command"]
    assert m["config"]["alpha"] == 0.2 and m["config"]["lambda"] == 0.95
    assert len(m["config_hash"]) == 16 and m["experiment"].startswith("mcar3d-drl-")
    assert m["libraries"]["lcm"] and m["code_version"] and m["start_utc"] <= m["end_utc"]
    assert [r["run"] for r in m["run_results"]] == [0, 1, 2]
    assert m["run_results"][1]["policy"] == "policies/drl-run01.qtab"
    # the per-run results are the log's
    g = drl_logs.load([tmp_path / "e"])[("mcar3d", "drl")]
    fin = g.paper_index[:, -6:].mean(axis=1)
    assert [r["final_index"] for r in m["run_results"]] == pytest.approx(list(fin))
    assert {r.experiment for r in g.runs_info} == {m["experiment"]}
    assert {r.config_hash for r in g.runs_info} == {m["config_hash"]}


def test_hash_covers_the_configuration_not_the_seed(drl_train, tmp_path):
    base = train(drl_train, tmp_path / "a", runs=1, episodes=3)
    same = train(drl_train, tmp_path / "b", "--alpha", "0.20", "--jobs", "1", runs=2,
                 episodes=3, seed=7)
    other = train(drl_train, tmp_path / "c", "--alpha", "0.4", runs=1, episodes=3)
    friction = train(drl_train, tmp_path / "d", "--friction", "1", runs=1, episodes=3)
    longer = train(drl_train, tmp_path / "e", runs=1, episodes=4)
    assert base["config_hash"] == same["config_hash"]  # the default is 0.2; seed, runs, jobs
    assert len({base["config_hash"], other["config_hash"], friction["config_hash"],
                longer["config_hash"]}) == 4


def test_non_empty_folder_refused_then_overwritten(drl_train, tmp_path):
    out = tmp_path / "e"
    train(drl_train, out, runs=3)
    before = (out / "train.lcmlog").read_bytes()
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", 1, "--episodes",
             6, "--quiet", "--out", out])
    assert r.returncode == 2
    assert "not empty" in r.stderr and "--overwrite" in r.stderr
    assert (out / "train.lcmlog").read_bytes() == before  # nothing lost
    (out / "notes.txt").write_text("mine")
    m = train(drl_train, out, "--overwrite", runs=1)
    assert sorted(p.name for p in (out / "policies").iterdir()) == ["drl-run00.qtab"]
    assert (out / "notes.txt").read_text() == "mine"  # only what drl-train writes is removed
    assert m["runs"] == 1 and len(m["run_results"]) == 1


def eval_selection(args):
    r = run([BIN / "drl-eval", "--problem", "mcar3d", "--select-episodes", 1, "--episodes", 1,
             *args])
    assert r.returncode == 0, r.stderr
    return [l for l in r.stderr.splitlines() if "select" in l], r.stdout


def test_best_of_n_reads_the_manifest_not_the_folder(drl_train, tmp_path):
    # An earlier 3-run experiment's policies stay in a shared policy folder; a 1-run rerun
    # writes only run 00. Best of N from the rerun's manifest must not see runs 01 and 02.
    pol = tmp_path / "policies"
    for runs in (3, 1):
        r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", runs,
                 "--episodes", 4, "--quiet", "--log", tmp_path / "drl.lcmlog",
                 "--policy-dir", pol])
        assert r.returncode == 0, r.stderr
    assert len(list(pol.glob("drl-run*.qtab"))) == 3
    man = tmp_path / "drl.manifest.json"
    assert [x["run"] for x in json.loads(man.read_text())["run_results"]] == [0]
    r = run([BIN / "drl-eval", "--problem", "mcar3d", "--episodes", 1, "--experiment", man])
    assert r.returncode == 0, r.stderr
    assert "drl-run00.qtab" in r.stdout and "run01" not in r.stdout + r.stderr
    # and with a folder: every listed run is a candidate, in run order
    train(drl_train, tmp_path / "e", runs=3, episodes=4)
    (tmp_path / "e" / "policies" / "drl-run07.qtab").write_bytes(
        (tmp_path / "e" / "policies" / "drl-run00.qtab").read_bytes())
    sel, _ = eval_selection(["--experiment", tmp_path / "e"])
    assert len(sel) == 3 and all("/3 " in l for l in sel)
    assert "run07" not in "".join(sel)
    assert ["drl-run00", "drl-run01", "drl-run02"] == [l.split("/")[-1][:9] for l in sel]


def test_eval_refuses_a_bad_manifest(tmp_path):
    bad = tmp_path / "manifest.json"
    bad.write_text('{"format": "something else"}')
    r = run([BIN / "drl-eval", "--problem", "mcar3d", "--experiment", bad])
    assert r.returncode == 1 and "not a drl-train manifest" in r.stderr


@pytest.fixture(scope="module")
def seeds_and_alpha(tmp_path_factory):
    d = tmp_path_factory.mktemp("pool")
    exe = BIN / "drl-train"
    for s in (1, 2, 3, 4):
        train(exe, d / f"seed{s}", runs=2, episodes=5, seed=s)
    train(exe, d / "alpha", "--alpha", "0.4", runs=2, episodes=5)
    return d


def test_four_seeds_pool_and_another_alpha_is_its_own_row(seeds_and_alpha, tmp_path):
    d = seeds_and_alpha
    seeds = [d / f"seed{s}" for s in (1, 2, 3, 4)]
    data = drl_logs.load(seeds)
    assert len(data) == 1
    g = data[("mcar3d", "drl")]
    assert g.nruns == 8 and sorted(set(g.seeds)) == [1, 2, 3, 4]
    # the pooled mean is the mean of the four experiments' runs, none replaced
    each = [drl_logs.load([p])[("mcar3d", "drl")].paper_index for p in seeds]
    assert g.paper_index.mean() == pytest.approx(np.concatenate(each).mean())
    md = tmp_path / "t.md"
    r = run([sys.executable, PLOT, *seeds, d / "alpha", "--table", md])
    assert r.returncode == 0, r.stderr
    rows = [l for l in md.read_text().splitlines() if l.startswith("| DRL")]
    assert len(rows) == 2
    assert rows[0].startswith("| DRL (alpha 0.2) |") and "8 x 5 (seeds 1, 2, 3, 4)" in rows[0]
    assert rows[1].startswith("| DRL (alpha 0.4) |") and "| 2 x 5 |" in rows[1]
    js = json.loads(md.with_suffix(".json").read_text())
    assert [x["runs"] for x in js["groups"]] == [8, 2]


def test_the_same_log_twice_counts_once(seeds_and_alpha):
    d = seeds_and_alpha
    data = drl_logs.load([d / "seed1", d / "seed1" / "train.lcmlog"])
    assert data[("mcar3d", "drl")].nruns == 2


def test_export_tidy_csv(seeds_and_alpha, tmp_path):
    d = seeds_and_alpha
    out = tmp_path / "x.csv"
    r = run([sys.executable, LOGS, "export", d / "seed1", d / "seed2", d / "alpha",
             "--csv", out])
    assert r.returncode == 0, r.stderr
    rows = list(csv.DictReader(out.open()))
    assert len(rows) == 3 * 2 * 5
    for col in ("experiment", "config_hash", "alpha", "scheme", "seed", "run", "episode",
                "steps", "paper_index", "joint_return", "agent0_return", "agent1_return",
                "explore"):
        assert col in rows[0]
    g = drl_logs.load([d / "seed2"])[("mcar3d", "drl")]
    mine = [x for x in rows if x["seed"] == "2" and x["run"] == "1"]
    assert [int(x["episode"]) for x in mine] == [1, 2, 3, 4, 5]
    assert [float(x["paper_index"]) for x in mine] == pytest.approx(list(g.paper_index[1]))
    assert float(mine[0]["explore"]) == pytest.approx(0.06)  # epsilon at episode 1
    runs = list(csv.DictReader((tmp_path / "x-runs.csv").open()))
    assert len(runs) == 6
    assert {x["alpha"] for x in runs} == {"0.2", "0.4"}
    r = run([sys.executable, LOGS, "export", d / "seed1"])
    assert r.returncode == 2 and "--csv" in r.stderr


def test_export_parquet_matches_csv(seeds_and_alpha, tmp_path):
    import pyarrow.parquet as pq
    d = seeds_and_alpha
    ins = [d / "seed1", d / "seed2", d / "alpha"]
    assert run([sys.executable, LOGS, "export", *ins, "--csv", tmp_path / "x.csv"]).returncode == 0
    r = run([sys.executable, LOGS, "export", *ins, "--parquet", tmp_path / "x.parquet"])
    assert r.returncode == 0, r.stderr
    for name in ("x", "x-runs"):
        rows = list(csv.DictReader((tmp_path / f"{name}.csv").open()))
        table = pq.read_table(tmp_path / f"{name}.parquet").to_pylist()
        assert len(table) == len(rows) and list(table[0]) == list(rows[0])
        for a, b in zip(table, rows):
            for k, v in b.items():
                if v == "":
                    assert a[k] is None, (name, k)
                elif isinstance(a[k], float):
                    assert a[k] == pytest.approx(float(v)), (name, k)
                else:
                    assert str(a[k]) == v, (name, k)
    types = pq.read_schema(tmp_path / "x.parquet")
    assert str(types.field("paper_index").type) == "double"
    assert str(types.field("episode").type) == "int64"
    r = run([sys.executable, LOGS, "export", *ins, "--csv", tmp_path / "y.csv", "--parquet",
             tmp_path / "y.parquet"])
    assert r.returncode == 2 and "not allowed with" in r.stderr


def test_bootstrap_band_hand_computed():
    # Resampling 4 values from {1, 2, 3, 4}: the mean's exact distribution has
    # P(mean <= 1.25) = 5/256 = 0.0195 and P(mean <= 1.5) = 15/256 = 0.0586, so its 2.5 %
    # quantile is 1.5, and by symmetry the 97.5 % quantile is 3.5.
    lo, hi = drl_stats.bootstrap_band(np.array([1.0, 2.0, 3.0, 4.0]), n_boot=20000, seed=3)
    assert (lo, hi) == (1.5, 3.5)
    # per episode, over whole runs: a constant column has a zero-width band
    y = np.array([[1.0, 5.0], [2.0, 5.0], [3.0, 5.0], [4.0, 5.0]])
    lo, hi = drl_stats.bootstrap_band(y, n_boot=20000, seed=3)
    assert list(lo) == [1.5, 5.0] and list(hi) == [3.5, 5.0]


def test_wilson_hand_computed():
    # 8 of 10, z = 1.96: centre (0.8 + 0.19208) / 1.38416 = 0.71674, half-width
    # 1.96 * sqrt(0.016 + 0.009604) / 1.38416 = 0.22658
    lo, hi = drl_stats.wilson(8, 10)
    assert lo == pytest.approx(0.71674 - 0.22658, abs=2e-5)
    assert hi == pytest.approx(0.71674 + 0.22658, abs=2e-5)
    # 0 of 10: the interval is [0, z^2 / (n + z^2)] = [0, 3.8415 / 13.8415]
    lo, hi = drl_stats.wilson(0, 10)
    assert lo == 0.0 and hi == pytest.approx(3.8415 / 13.8415, abs=1e-4)
    with pytest.raises(ValueError):
        drl_stats.wilson(11, 10)


def test_figure_png_200_dpi_and_pdf(seeds_and_alpha, tmp_path):
    d = seeds_and_alpha
    png = tmp_path / "f.png"
    r = run([sys.executable, PLOT, d / "seed1", d / "alpha", "--png", png])
    assert r.returncode == 0, r.stderr
    data = png.read_bytes()
    i = data.index(b"pHYs")
    ppm = struct.unpack(">I", data[i + 4:i + 8])[0]
    assert round(ppm * 0.0254) == 200
    assert (tmp_path / "f.pdf").read_bytes()[:5] == b"%PDF-"


def test_killed_training_keeps_a_manifest_of_its_finished_runs(drl_train, tmp_path):
    out = tmp_path / "e"
    p = start_mcar3d_training(drl_train, "drl", 6, "--out", out)

    def two_runs_done():
        try:
            return len(json.loads((out / "manifest.json").read_text())["run_results"]) >= 2
        except (OSError, ValueError, KeyError):
            return False

    try:
        wait_until(p, two_runs_done, 120, every=0.02)
        p.kill()
    finally:
        stop_process(p)
    m = json.loads((out / "manifest.json").read_text())  # still valid JSON (atomic rewrite)
    if p.returncode == 0:
        pytest.skip("training finished before it could be killed")
    assert m["status"] == "running" and 2 <= len(m["run_results"]) < 6
    for r in m["run_results"]:
        assert (out / r["policy"]).exists()
    sel, _ = eval_selection(["--experiment", out])
    assert len(sel) == len(m["run_results"])


def test_eval_summary_as_json(drl_train, tmp_path):
    train(drl_train, tmp_path / "e", runs=2, episodes=4)
    r = run([BIN / "drl-eval", "--problem", "mcar3d", "--select-episodes", 1, "--episodes", 3,
             "--experiment", tmp_path / "e", "--summary", tmp_path / "eval.txt"])
    assert r.returncode == 0, r.stderr
    js = json.loads((tmp_path / "eval.json").read_text())
    assert js["episodes"] == 3 and js["candidates"] == 2
    assert js["policy"].endswith(".qtab") and js["policy"] in (tmp_path / "eval.txt").read_text()
    lo, hi = drl_stats.wilson(js["goals"], 3)
    assert js["percent_wilson95"] == pytest.approx([100 * lo, 100 * hi])
