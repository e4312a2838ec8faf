"""decrl.stats' aggregate statistics (IQM, probability of improvement, performance profiles
and their stratified-bootstrap intervals) against values computed by hand on fixed data, and
drl-plot's tables carrying them."""
import json
import sys

import numpy as np
import pytest

from conftest import run, tool
from decrl import stats

X = np.array([3., 1, 4, 1, 5, 9, 2, 6, 5, 3, 5])
Y = np.array([2., 7, 1, 8, 2, 8])


def test_iqm_by_hand():
    # sorted X: 1 1 | 2 3 3 4 5 5 5 | 6 9 -> floor(11/4) = 2 cut from each end: 27 / 7
    # (rliable 1.2.0's aggregate_iqm gives 3.857142857142857 on the same data)
    assert stats.iqm(X) == pytest.approx(27 / 7, abs=1e-12)
    assert stats.iqm([1., 2, 3]) == 2.0  # n < 4: nothing cut, the mean
    assert stats.iqm([0., 10, 20, 1000]) == 15.0  # one cut from each end
    with pytest.raises(ValueError, match="empty"):
        stats.iqm([])


def test_prob_improvement_by_hand():
    # per x, the y below it plus half the ties, summed over X: 30 of 11 * 6 = 66 pairs
    # (rliable's probability_of_improvement: 0.45454545454545453)
    assert stats.prob_improvement(X, Y) == pytest.approx(30 / 66, abs=1e-12)
    assert stats.prob_improvement(X, Y) + stats.prob_improvement(Y, X) == pytest.approx(1.0)
    assert stats.prob_improvement([5., 6], [1., 2, 3]) == 1.0
    assert stats.prob_improvement([2.], [2.]) == 0.5


def test_performance_profile_by_hand():
    # fraction strictly above: tau 0 -> 11/11, tau 3 -> 6/11 (4 5 9 6 5 5; the 3s are not
    # above), tau 4.5 -> 5/11, tau 9 -> 0
    p = stats.performance_profile(X, [0, 3, 4.5, 9])
    assert np.allclose(p, [1.0, 6 / 11, 5 / 11, 0.0])


def test_intervals_reproducible_and_cover_the_estimate():
    rng = np.random.default_rng(7)
    a = rng.normal(0, 1, 40)
    strata = np.repeat([1, 2], 20)
    m, lo, hi = stats.iqm_ci(a, strata, seed=3)
    assert (m, lo, hi) == stats.iqm_ci(a, strata, seed=3)
    assert lo < m < hi
    assert stats.iqm_ci(a, strata, seed=4) != (m, lo, hi)
    # a sample of one repeated value has a zero-width interval
    assert stats.iqm_ci(np.full(8, 2.5)) == (2.5, 2.5, 2.5)
    p, plo, phi = stats.prob_improvement_ci(a + 1.0, a, strata, strata, seed=1)
    assert plo < p < phi and 0.5 < plo
    prof, blo, bhi = stats.performance_profile_band(a, [-10, 0, 10], strata, seed=1)
    assert np.allclose(prof, [1.0, (a > 0).mean(), 0.0])
    assert np.all(blo <= prof) and np.all(prof <= bhi)
    assert blo[0] == bhi[0] == 1.0 and blo[2] == bhi[2] == 0.0


def test_stratified_resampling_keeps_each_stratum():
    rng = np.random.default_rng(0)
    strata = np.array([5, 5, 5, 9, 9])
    idx = stats.stratified_indices(5, strata, 200, rng)
    assert idx.shape == (200, 5)
    assert np.all(np.isin(idx[:, :3], [0, 1, 2])) and np.all(np.isin(idx[:, 3:], [3, 4]))
    # a stratum of one run is always that run: its value never varies between resamples
    idx = stats.stratified_indices(3, [1, 2, 2], 50, rng)
    assert np.all(idx[:, 0] == 0)
    with pytest.raises(ValueError, match="labels for 3 runs"):
        stats.stratified_indices(3, [1, 2], 5, rng)


def test_interval_of_a_known_two_point_case():
    # x: two runs 0 and 1 in one stratum; IQM of two values cuts nothing: the resampled mean
    # is 0, 0.5 or 1 with probabilities 1/4, 1/2, 1/4, so the 95 % percentile interval is
    # [0, 1] and about half of the resamples equal 0.5
    m, lo, hi = stats.iqm_ci([0., 1.], n_boot=4000, seed=0)
    assert (m, lo, hi) == (0.5, 0.0, 1.0)


def test_authors_window():
    assert stats.authors_window_start(300) == 210  # episodes 210..300: 91 of them
    assert stats.authors_window_start(8) == 6
    c = np.arange(2 * 300, dtype=float).reshape(2, 300)
    assert np.allclose(stats.authors_window_finals(c), [np.mean(np.arange(209, 300)),
                                                        np.mean(np.arange(509, 600))])
    with pytest.raises(ValueError):
        stats.authors_window_start(0)


def test_tables_carry_iqm_and_probability_of_improvement(small_logs, tmp_path):
    md = tmp_path / "table2.md"
    r = run([sys.executable, tool("drl-plot"), *small_logs, "--table", md])
    assert r.returncode == 0, r.stderr
    text = md.read_text()
    assert "IQM, paper index [95 % CI]" in text and "P(DRL better), joint-goal" in text
    assert "authors' window" in text and "-221.47 +- 4.57" in text
    js = json.loads(md.with_suffix(".json").read_text())
    g = {x["scheme"]: x for x in js["groups"]}
    assert js["bootstrap"]["seed"] == 20211206
    a = g["crl5"]["aggregate"]["paper_index"]
    lo, hi = a["p_drl_better_ci95"]
    assert 0.0 <= lo <= a["p_drl_better"] <= hi <= 1.0
    assert "p_drl_better" not in g["drl"]["aggregate"]["paper_index"]
    # episodes 6..8 of 8 runs' curves, as the authors' code computes it
    assert g["crl5"]["authors_window"] == [6, 8]
    # the same data give the same table (the bootstrap is seeded)
    md2 = tmp_path / "again.md"
    assert run([sys.executable, tool("drl-plot"), *small_logs, "--table", md2]).returncode == 0
    assert md2.read_text() == text


def test_profile_figure(small_logs, drl_train, tmp_path):
    png = tmp_path / "profiles.png"
    r = run([sys.executable, tool("drl-plot"), *small_logs, "--profile", png])
    assert r.returncode == 0, r.stderr
    # two configurations of one scheme (their own colours), beside the three schemes
    log = tmp_path / "alpha.lcmlog"
    assert run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", 3,
                "--episodes", 8, "--alpha", 0.3, "--quiet", "--log", log]).returncode == 0
    r = run([sys.executable, tool("drl-plot"), *small_logs, log, "--profile",
             tmp_path / "two.png"])
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert png.with_suffix(".pdf").read_bytes()[:5] == b"%PDF-"


def test_seeds_table_uses_the_authors_window(small_logs, tmp_path):
    # one "seed folder" holding the three logs: its row is the authors' window, episodes 6-8
    from decrl import logs
    d = tmp_path / "s1"
    d.mkdir()
    for p in small_logs:
        (d / p.name).write_bytes(p.read_bytes())
    md = tmp_path / "seeds.md"
    r = run([sys.executable, tool("drl-seeds"), d, "--table", md])
    assert r.returncode == 0, r.stderr
    g = logs.load([str(p) for p in small_logs])[("mcar3d", "crl5")]
    want = g.paper_index[:, 5:].mean()
    js = json.loads(md.with_suffix(".json").read_text())
    assert js["CRL-5a"][0]["final"] == pytest.approx(want)
    assert js["CRL-5a"][0]["final_last100"] == pytest.approx(g.paper_index.mean())
    assert "authors' window" in md.read_text()


def test_drl_train_prints_the_authors_window(drl_train, tmp_path):
    import re
    from decrl import logs
    r = run([drl_train, "--problem", "mcar3d", "--scheme", "drl", "--runs", 2, "--episodes", 10,
             "--quiet", "--out", tmp_path / "e"])
    assert r.returncode == 0, r.stderr
    m = re.search(r"authors' window \(episodes (\d+)-(\d+)\): (-?[0-9.]+) \(paper index\), "
                  r"(-?[0-9.]+) \(joint-goal return\)", r.stdout)
    assert m, r.stdout
    assert (int(m[1]), int(m[2])) == (7, 10)  # ceil(0.7 * 10) = 7
    g = logs.load([str(tmp_path / "e")])[("mcar3d", "drl")]
    assert float(m[3]) == pytest.approx(g.paper_index[:, 6:].mean(), abs=0.006)
    assert float(m[4]) == pytest.approx(g.global_return[:, 6:].mean(), abs=0.006)


def test_make_seeds_option():
    import subprocess
    from conftest import ROOT
    r = subprocess.run(["make", "-n", "--no-print-directory", "reproduce-mcar3d", "SEEDS=3"],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert 'MCAR3D_EXTRA_SEEDS="2 3"' in r.stdout
    r = subprocess.run(["make", "-n", "--no-print-directory", "reproduce-mcar3d", "SEEDS=many"],
                       cwd=ROOT, capture_output=True, text=True)
    assert r.returncode != 0 and "SEEDS=many: give a number of seeds" in r.stderr
