#!/usr/bin/env python3
"""drl_seeds: the spread of a 25-run experiment over independent seeds.

    drl_seeds.py --table OUT.md [--name NAME ...] SEED_DIR [SEED_DIR ...]

Each SEED_DIR holds one complete experiment (the logs drl-train wrote with one --seed). Writes a
markdown table with one row per seed: final performance (paper index and joint-goal return) and
time to threshold for every scheme, then the mean and spread over seeds. The mean return over 25
runs is dominated by the odd run that does not converge, so a single 25-run experiment can sit
several standard errors from another; this table shows how far.
"""
from __future__ import annotations

import drl_cli  # noqa: E402  (first: re-runs the tool in .venv when started by another Python)

drl_cli.in_venv()

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import drl_logs  # noqa: E402
from drl_logs import LogError  # noqa: E402
from drl_plot import ORDER, PAPER, label  # noqa: E402


def summarise(s, thr):
    w = min(100, s.nepisodes)
    curve = s.paper_index.mean(axis=0)
    return dict(final=s.paper_index[:, -w:].mean(), joint=s.global_return[:, -w:].mean(),
                ttt=drl_logs.first_at_or_above(curve, thr),
                seed=s.runs_info[0].seed if s.runs_info else None)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="drl_seeds.py", description=__doc__.split("\n")[0])
    ap.add_argument("dirs", nargs="+", help="one folder of drl-train logs per seed")
    ap.add_argument("--table", required=True)
    ap.add_argument("--name", action="append", dest="names",
                    help="row name, once per folder in order (default: folder names)")
    args = ap.parse_args(argv)
    rows = []
    try:
        for d in args.dirs:
            logs = sorted(Path(d).glob("*.lcmlog"))
            if not logs:
                raise LogError(f"{d}: no .lcmlog files")
            rows.append(drl_logs.load([str(p) for p in logs if not p.name.startswith("eval")]))
        drl_cli.output_file("drl_seeds", "--table", args.table)
    except (LogError, OSError) as ex:
        print(f"drl_seeds: {ex}", file=sys.stderr)
        return 1
    problem = next(iter(rows[0]))[0]
    thr = PAPER.get(problem, {}).get("threshold", 0.0)
    schemes = [s for s in ORDER.get(problem, []) if (problem, s) in rows[0]]
    names = args.names or [Path(d).name for d in args.dirs]
    if len(names) != len(args.dirs):
        ap.error(f"--name given {len(names)} times for {len(args.dirs)} folders")
    head = "| experiment | " + " | ".join(
        f"{label(problem, s)} final (paper index / joint-goal) | {label(problem, s)} time to th."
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
    Path(args.table).write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
