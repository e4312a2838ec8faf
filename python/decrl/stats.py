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
