"""drl-seeds: the spread of an experiment (the paper's: 25 runs) over independent seeds.

    drl-seeds --table OUT.md [--png SPREAD.png] [--name NAME ...] SEED_DIR [SEED_DIR ...]

Each SEED_DIR holds one complete experiment per scheme, all with one --seed: drl-train --out
folders (SEED_DIR/<scheme>/manifest.json) or bare logs (SEED_DIR/*.lcmlog). Writes a
markdown table with one row per seed: final performance (paper index and joint-goal return, over
the authors' window: episodes ceil(0.7 E)..E, 210-300 of 300) and
time to threshold for every scheme, then the mean and spread over seeds. The mean return over 25
runs is dominated by the odd run that does not converge, so a single 25-run experiment can sit
several standard errors from another; this table shows how far.
"""
from __future__ import annotations


import argparse
import json
import sys
from pathlib import Path

import numpy as np

from decrl import logs as drl_logs
from decrl import stats as drl_stats
from decrl.logs import LogError
from decrl.labels import ORDER, PAPER, label
from decrl import cli as drl_cli


def summarise(s, thr):
    """final and joint: the authors' window (episodes ceil(0.7 E)..E, what produced Table 2);
    final_last100: the last 100 episodes (the paper's text)."""
    w = drl_stats.final_window(s.nepisodes)
    curve = s.paper_index.mean(axis=0)
    return dict(final=float(drl_stats.authors_window_finals(s.paper_index).mean()),
                joint=float(drl_stats.authors_window_finals(s.global_return).mean()),
                final_last100=float(s.paper_index[:, -w:].mean()),
                ttt=drl_stats.first_at_or_above(curve, thr),
                seed=s.runs_info[0].seed if s.runs_info else None)


@drl_cli.command("drl-seeds")
def main(argv=None):
    ap = argparse.ArgumentParser(prog="drl-seeds", description=__doc__.split("\n")[0])
    ap.add_argument("dirs", nargs="+", help="one folder of drl-train logs per seed")
    ap.add_argument("--table", required=True)
    ap.add_argument("--png", help="also a figure of the spread (PNG at 200 dpi, and a PDF)")
    ap.add_argument("--name", action="append", dest="names",
                    help="row name, once per folder in order (default: folder names)")
    args = ap.parse_args(argv)
    rows = []
    try:
        for d in args.dirs:
            inputs = [str(p.parent) for p in sorted(Path(d).glob("*/manifest.json"))]
            inputs += [str(p) for p in sorted(Path(d).glob("*.lcmlog"))
                       if not p.name.startswith("eval")]
            if not inputs:
                raise LogError(f"{d}: no experiment folders (*/manifest.json) or .lcmlog files")
            rows.append(drl_logs.load(inputs))
        drl_cli.output_file("drl-seeds", "--table", args.table)
    except (LogError, OSError) as ex:
        print(f"drl-seeds: {ex}", file=sys.stderr)
        return 1
    problem = next(iter(rows[0]))[0]
    thr = PAPER.get(problem, {}).get("threshold", 0.0)
    schemes = [s for s in ORDER.get(problem, []) if (problem, s) in rows[0]]
    names = args.names or [Path(d).name for d in args.dirs]
    if len(names) != len(args.dirs):
        ap.error(f"--name given {len(names)} times for {len(args.dirs)} folders")
    head = "| experiment | " + " | ".join(
        f"{label(problem, s)} final, authors' window (paper index / joint-goal) | "
        f"{label(problem, s)} time to th."
        for s in schemes) + " |"
    lines = [head, "|---|" + "---|---|" * len(schemes)]
    table = {s: [] for s in schemes}
    for name, data in zip(names, rows):
        cells = []
        for s in schemes:
            r = summarise(data[(problem, s)], thr)
            table[s].append(r)
            cells.append(f"{r['final']:.2f} / {r['joint']:.2f} | {r['ttt'] or 'not reached'}")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    cells = []
    for s in schemes:
        f = np.array([r["final"] for r in table[s]])
        j = np.array([r["joint"] for r in table[s]])
        t = np.array([r["ttt"] for r in table[s] if r["ttt"]], float)
        cells.append(f"{f.mean():.2f} (sd {f.std(ddof=1) if len(f) > 1 else 0:.2f}) / "
                     f"{j.mean():.2f} | {t.mean():.0f} (range {t.min():.0f}-{t.max():.0f})"
                     if len(t) else f"{f.mean():.2f} / {j.mean():.2f} | n/a")
    lines.append("| **mean over experiments** | " + " | ".join(cells) + " |")
    cells = []
    for s in schemes:
        p = PAPER.get(problem, {}).get(s, {})
        cells.append(f"{p.get('final', 'n/a')} / n/a | {p.get('ttt', 'n/a')}")
    lines.append("| paper | " + " | ".join(cells) + " |")
    drl_cli.write_text(args.table, "\n".join(lines) + "\n")
    drl_cli.write_text(Path(args.table).with_suffix(".json"), json.dumps(
        {label(problem, s): [dict(r, experiment=n) for r, n in zip(table[s], names)]
         for s in schemes}, indent=1) + "\n")
    if args.png:
        plot_spread(problem, schemes, table, names, args.png)
    return 0


def plot_spread(problem, schemes, table, names, png):
    """Final performance and time to threshold of every experiment, per scheme, with the
    paper's values: how far one 25-run experiment may sit from another."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    for k, s in enumerate(schemes):
        p = PAPER.get(problem, {}).get(s, {})
        for ax, key, pkey in ((axes[0], "final", "final"), (axes[1], "ttt", "ttt")):
            v = [r[key] for r in table[s] if r[key] is not None]
            x = k + np.linspace(-0.15, 0.15, len(v)) if len(v) > 1 else [k] * len(v)
            ax.plot(x, v, "o", color=f"C{k}", label="experiments" if k == 0 else None)
            if v:
                ax.plot([k - 0.25, k + 0.25], [np.mean(v)] * 2, color=f"C{k}", lw=2)
            if p.get(pkey) is not None:
                ax.plot([k], [p[pkey]], marker="*", ms=12, mfc="none", mec="black",
                        ls="none", label="paper" if k == 0 else None)
    for ax, t in ((axes[0], "final performance (paper index, authors' window)"),
                  (axes[1], "time to threshold (episode)")):
        ax.set_xticks(range(len(schemes)), [label(problem, s) for s in schemes])
        ax.set_title(t)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"Spread over {len(names)} independent experiments (dots; bar: their mean; "
                 "star: the paper)", fontsize=10)
    fig.tight_layout()
    drl_cli.savefig(fig, png, dpi=200)
    drl_cli.savefig(fig, Path(png).with_suffix(".pdf"))
    plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
