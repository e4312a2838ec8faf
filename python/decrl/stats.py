"""Statistics for results over runs: bootstrap confidence bands, Wilson intervals, standard
errors and time to threshold, as plain functions of numpy arrays.

Conventions used by every table and figure of the tools (decrl.tools):
- a learning curve is the mean over runs, with a 95 % percentile bootstrap band: runs are
  resampled with replacement (whole runs, so each resample keeps a run's episodes together)
  and the band is the 2.5 and 97.5 percentiles of the resampled means, episode by episode;
- a final performance is quoted as mean +- one standard error of the mean over runs;
- a success rate (k successes in n trials) carries the 95 % Wilson score interval.
"""
from __future__ import annotations

import math

import numpy as np

Z95 = 1.959963984540054  # the standard normal's 97.5 % quantile


def bootstrap_band(y, level=0.95, n_boot=4000, seed=0):
    """Percentile bootstrap band of the mean over the rows of y (runs x episodes, or a 1-D
    array of per-run values). Returns (lo, hi) with y's trailing shape. The quantiles are
    taken with numpy's 'inverted_cdf' method (an order statistic, no interpolation), so the
    band's ends are means of actual resamples."""
    y = np.asarray(y, float)
    n = y.shape[0]
    if n == 0:
        raise ValueError("bootstrap_band: no runs")
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(n_boot, n))
    means = y[idx].mean(axis=1)
    a = (1.0 - level) / 2.0
    lo = np.quantile(means, a, axis=0, method="inverted_cdf")
    hi = np.quantile(means, 1.0 - a, axis=0, method="inverted_cdf")
    return lo, hi


def wilson(k, n, z=Z95):
    """Wilson score interval (lo, hi) of a binomial proportion k/n, as fractions."""
    if n <= 0:
        raise ValueError("wilson: n must be positive")
    if not 0 <= k <= n:
        raise ValueError(f"wilson: k={k} outside 0..{n}")
    p = k / n
    z2 = z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return max(0.0, centre - half), min(1.0, centre + half)


def wilson_pct(k, n, z=Z95):
    """The Wilson score interval of k/n as percentages (lo, hi)."""
    lo, hi = wilson(k, n, z)
    return 100.0 * lo, 100.0 * hi


def mean_se(x):
    """Mean and standard error of the mean (sample s.d. / sqrt(n); nan for one value)."""
    x = np.asarray(x, float)
    se = x.std(ddof=1) / math.sqrt(len(x)) if len(x) > 1 else float("nan")
    return float(x.mean()), float(se)


def first_at_or_above(curve, level, nth=1):
    """1-based episode at which curve is >= level for the nth time, or None."""
    hits = np.flatnonzero(np.asarray(curve) >= level)
    return int(hits[nth - 1]) + 1 if len(hits) >= nth else None


def md_head(*columns):
    """A markdown table's first two lines: the header row and a separator with one cell per
    column (so the two cannot disagree)."""
    return ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]


def final_window(nepisodes):
    """The paper's final-performance window: the last 100 episodes (all, if fewer)."""
    return min(100, nepisodes)


# Aggregate statistics over runs as the field now reads them (Agarwal et al., NeurIPS 2021,
# "Deep RL at the edge of the statistical precipice"; its library is rliable): the interquartile
# mean, the probability of improvement and performance profiles, each with a stratified
# bootstrap interval. The point estimates follow rliable's definitions exactly (IQM: scipy's
# trim_mean with 25 % cut from each end, that is floor(n/4) values; probability of improvement:
# the Mann-Whitney U statistic over n_x n_y, ties counting one half; profile: fraction of runs
# strictly above tau). The intervals are percentile intervals of a bootstrap that resamples
# runs with replacement within each stratum (seed) separately, with numpy's generator seeded,
# so a table's intervals are the same on every machine for the same data and seed.

def iqm(x):
    """Interquartile mean of the 1-D sample x: the mean of what is left after removing the
    floor(n/4) lowest and floor(n/4) highest values (rliable's aggregate_iqm). Along the last
    axis for a 2-D array (one sample per row)."""
    x = np.sort(np.asarray(x, float), axis=-1)
    n = x.shape[-1]
    if n == 0:
        raise ValueError("iqm: empty sample")
    k = n // 4
    return x[..., k:n - k].mean(axis=-1)


def prob_improvement(x, y):
    """P(X > Y) + P(X = Y) / 2 for one run drawn from x and one from y: the Mann-Whitney U
    statistic of x against y over len(x) * len(y) (rliable's probability_of_improvement)."""
    x = np.asarray(x, float)
    ys = np.sort(np.asarray(y, float))
    if len(x) == 0 or len(ys) == 0:
        raise ValueError("prob_improvement: empty sample")
    below = np.searchsorted(ys, x, side="left")
    le = np.searchsorted(ys, x, side="right")
    return float((below + 0.5 * (le - below)).sum() / (len(x) * len(ys)))


def performance_profile(x, taus):
    """Fraction of the runs x whose score is strictly above each tau (rliable's score
    distribution for one task)."""
    x = np.asarray(x, float)
    taus = np.asarray(taus, float)
    if len(x) == 0:
        raise ValueError("performance_profile: empty sample")
    return (x[None, :] > taus[:, None]).mean(axis=1)


def _strata(n, strata):
    if strata is None:
        return [np.arange(n)]
    strata = np.asarray(strata)
    if strata.shape != (n,):
        raise ValueError(f"strata: {strata.shape[0] if strata.ndim else 0} labels for {n} runs")
    return [np.flatnonzero(strata == s) for s in np.unique(strata)]


def stratified_indices(n, strata, n_boot, rng):
    """n_boot rows of n run indices: each stratum's runs resampled with replacement among
    themselves (a stratum keeps its size), strata in the order of np.unique."""
    parts = [ix[rng.integers(0, len(ix), size=(n_boot, len(ix)))] for ix in _strata(n, strata)]
    return np.concatenate(parts, axis=1)


def _percentile_ci(samples, level):
    a = 100.0 * (1.0 - level) / 2.0
    lo, hi = np.percentile(samples, [a, 100.0 - a], axis=0)
    return lo, hi


def iqm_ci(x, strata=None, level=0.95, n_boot=2000, seed=0):
    """IQM of x and its stratified-bootstrap percentile interval: (iqm, lo, hi)."""
    x = np.asarray(x, float)
    rng = np.random.default_rng(seed)
    boots = iqm(x[stratified_indices(len(x), strata, n_boot, rng)])
    lo, hi = _percentile_ci(boots, level)
    return float(iqm(x)), float(lo), float(hi)


def prob_improvement_ci(x, y, strata_x=None, strata_y=None, level=0.95, n_boot=2000, seed=0):
    """Probability of improvement of x over y and its interval: x and y resampled
    independently, each within its strata. Returns (p, lo, hi)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    rng = np.random.default_rng(seed)
    ix = stratified_indices(len(x), strata_x, n_boot, rng)
    iy = stratified_indices(len(y), strata_y, n_boot, rng)
    boots = np.array([prob_improvement(x[a], y[b]) for a, b in zip(ix, iy)])
    lo, hi = _percentile_ci(boots, level)
    return prob_improvement(x, y), float(lo), float(hi)


def performance_profile_band(x, taus, strata=None, level=0.95, n_boot=2000, seed=0):
    """The performance profile of x at taus and its pointwise bootstrap band: (p, lo, hi)."""
    x = np.asarray(x, float)
    taus = np.asarray(taus, float)
    rng = np.random.default_rng(seed)
    idx = stratified_indices(len(x), strata, n_boot, rng)
    xs = np.sort(x[idx], axis=1)
    # fraction strictly above tau = 1 - (count <= tau) / n, one resample per row
    above = np.stack([1.0 - np.searchsorted(r, taus, side="right") / len(x) for r in xs])
    lo, hi = _percentile_ci(above, level)
    return performance_profile(x, taus), lo, hi


def authors_window_start(nepisodes):
    """First episode (1-based) of the authors' final-performance window: their code
    (MC3D_run.m) averages the run-averaged curve over episodes ceil(0.7 E)..E, that is
    episodes 210-300 (91 episodes) for E = 300, not the last 100 the paper's text names."""
    if nepisodes <= 0:
        raise ValueError("authors_window_start: no episodes")
    return math.ceil(0.7 * nepisodes)


def authors_window_finals(curves):
    """Per-run means over the authors' window of a runs x episodes array (their index is
    the mean of these: the mean of the run-averaged curve over the same episodes)."""
    curves = np.asarray(curves, float)
    return curves[:, authors_window_start(curves.shape[1]) - 1:].mean(axis=1)
