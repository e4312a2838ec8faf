"""Performance profiles (Agarwal et al. 2021): for each score tau, the fraction of runs whose
final score is above tau, with a 95 % stratified-bootstrap band, one curve per scheme. A
profile shows the whole distribution over runs where a mean +- s.e. shows one number: a curve
that lies above another everywhere is better for every threshold (stochastic dominance)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from decrl import stats
from decrl import cli as drl_cli


def plot_profiles(groups, png, panels, label_of, colour_of, seed=0, title=""):
    """groups: the schemes; panels: (name, function group -> per-run scores) pairs, one axis
    each. Writes png (200 dpi) and a PDF beside it."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(panels), figsize=(6.2 * len(panels), 4.6), squeeze=False)
    for ax, (name, scores) in zip(axes[0], panels):
        per = [np.asarray(scores(g), float) for g in groups]
        allv = np.concatenate(per)
        span = float(allv.max() - allv.min()) or 1.0
        taus = np.linspace(allv.min() - 0.05 * span, allv.max() + 0.05 * span, 200)
        for g, x in zip(groups, per):
            p, lo, hi = stats.performance_profile_band(x, taus, strata=g.seeds, seed=seed)
            c = colour_of(g)
            ax.plot(taus, p, color=c, lw=1.5, label=f"{label_of(g)} ({len(x)} runs)")
            ax.fill_between(taus, lo, hi, color=c, alpha=0.2, lw=0)
        ax.set_xlabel(f"score tau ({name})")
        ax.set_ylabel("fraction of runs with score > tau")
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    fig.suptitle(title or "Performance profiles (95 % stratified bootstrap bands)", fontsize=9)
    fig.tight_layout()
    Path(png).parent.mkdir(parents=True, exist_ok=True)
    drl_cli.savefig(fig, png, dpi=200)
    drl_cli.savefig(fig, str(Path(png).with_suffix(".pdf")))
    plt.close(fig)
