"""drl-tuning-report: where the hill climbs of tools/reproduce_tuning.sh ended, against the
paper's Table 2 parameters, both as full 25-run experiments.

    drl-tuning-report OUT [--runs 25] [--episodes 300] [--seed S] [--jobs N] [--climb-seconds S]

OUT holds one drl-sweep hillclimb folder per scheme (OUT/drl, OUT/crl5, OUT/crl9). Trains the
climbed point and the Table 2 point of each scheme (drl-train --out OUT/final/..., skipped when
that experiment already finished) and writes OUT/tuning.md and OUT/tuning.json. The verdict per
scheme: the climbed point's final performance is within one standard error (of the Table 2
point's 25 runs) of the Table 2 point's, or better. Both are trained with --seed (default: the
seed after the climbs' last one, 2 for a climb on seed 1), not with a seed the climb used: the
climb picked its point as the best of many noisy means on those runs, so they flatter it; fresh
runs measure it without that bias.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

from decrl import cli as drl_cli
from decrl import logs as drl_logs

TABLE2 = {"drl": dict(alpha=0.2, **{"lambda": 0.95}, epsilon=0.06),
          "crl5": dict(alpha=0.25, **{"lambda": 0.95}, epsilon=0.06),
          "crl9": dict(alpha=0.2, **{"lambda": 0.95}, epsilon=0.06)}
LABEL = {"drl": "DRL", "crl5": "CRL-5a", "crl9": "CRL-9a"}


def train(folder, scheme, point, runs, episodes, seed, jobs):
    args = ["--problem", "mcar3d", "--scheme", scheme, "--runs", str(runs), "--episodes",
            str(episodes), "--seed", str(seed), "--quiet"]
    for k, v in point.items():
        args += [f"--{k}", f"{v:g}"]
    man = folder / "manifest.json"
    if man.exists():
        m = json.loads(man.read_text())
        cmd = [c for c in m.get("command", [])[1:]]
        if m.get("status") == "complete" and cmd[:len(args)] == args:
            return
    exe = drl_cli.program("drl-train")
    subprocess.run([str(exe), *args, "--jobs", str(jobs), "--out", str(folder), "--overwrite"],
                   check=True, stdout=subprocess.DEVNULL)


@drl_cli.command("drl-tuning-report")
def main(argv=None):
    ap = argparse.ArgumentParser(prog="drl-tuning-report", description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("--runs", type=int, default=25)
    ap.add_argument("--episodes", type=int, default=300)
    ap.add_argument("--seed", type=int, default=None,
                    help="seed of the final experiments (default: the one after the climbs' "
                    "last seed)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--climb-seconds", type=float, default=None)
    args = ap.parse_args(argv)
    out = Path(args.out)
    specs = {}
    for scheme in TABLE2:
        try:
            specs[scheme] = json.loads((out / scheme / "spec.json").read_text())
        except (OSError, ValueError):
            pass
    climb_seeds = sorted({s for sp in specs.values() for s in sp.get("seeds", [1])}) or [1]
    if args.seed is None:
        args.seed = climb_seeds[-1] + 1
    elif args.seed in climb_seeds:
        print(f"drl-tuning-report: warning: seed {args.seed} is one the climbs used; its runs "
              "flatter the point they picked", file=sys.stderr)
    rows, js = [], {}
    for scheme in TABLE2:
        f = out / scheme / "hillclimb.json"
        if not f.exists():
            print(f"drl-tuning-report: {f} missing: {scheme} not climbed (yet); left out",
                  file=sys.stderr)
            rows.append(f"| {LABEL[scheme]} | not climbed | | | | | | | |")
            continue
        hc = json.loads(f.read_text())
        peaks = specs.get(scheme, {}).get("peaks", 2)
        pairs = specs.get(scheme, {}).get("pairs", 0)
        probes = f"probes +-1..{peaks} steps" + (
            f", pairs +-1..{pairs} (not the authors')" if pairs else "")
        best = hc["best"]
        res = {}
        for name, point in (("climbed", best), ("table2", TABLE2[scheme])):
            folder = out / "final" / f"{scheme}-{name}"
            train(folder, scheme, point, args.runs, args.episodes, args.seed, args.jobs)
            res[name] = drl_logs.summarise_group(drl_logs.load([folder])[("mcar3d", scheme)])
        c, t = res["climbed"], res["table2"]
        ok = c["final_index"] >= t["final_index"] - t["final_index_se"]
        js[scheme] = dict(hillclimb=hc, climbed=c, table2=t, within_one_se_or_better=ok)
        pt = ", ".join(f"{k} {v:g}" for k, v in best.items())
        tp = ", ".join(f"{k} {v:g}" for k, v in TABLE2[scheme].items())
        rows.append(
            f"| {LABEL[scheme]} | {pt} | {hc['evaluations']} ({hc['rounds']} rounds, "
            f"{hc['sweeps']} sweeps, {probes}) | {c['final_index']:.2f} +- {c['final_index_se']:.2f} | "
            f"{tp} | {t['final_index']:.2f} +- {t['final_index_se']:.2f} | "
            f"{'yes' if ok else 'no'} | {c['ttt_index'] or 'not reached'} / "
            f"{t['ttt_index'] or 'not reached'} | {hc['env_steps'] / 1e6:.1f} M, "
            f"{hc['training_wall_s_sum_of_runs'] / 60:.1f} min |")
    if not js:
        print("drl-tuning-report: no finished climb in " + str(out), file=sys.stderr)
        return 1
    hc0 = next(iter(js.values()))["hillclimb"]
    nseeds = len(climb_seeds)
    seeds_txt = (f"seed {climb_seeds[0]}" if nseeds == 1 else
                 "seeds " + ", ".join(map(str, climb_seeds)) + f" pooled: {nseeds} x "
                 f"{hc0['best_result']['runs'] // nseeds} runs")
    lines = [
        "# Hill climbing the 3-D mountain car's parameters, from a bad start",
        "",
        f"Start alpha 0.5, lambda 0.8, epsilon 0.2; each evaluated point is the mean of "
        f"{hc0['best_result']['runs']} runs x {hc0['best_result']['episodes']}"
        f" episodes ({seeds_txt}), maximising the final performance by the paper's index; the point "
        f"reached and Table 2's are then each trained as {args.runs} runs x {args.episodes} "
        f"episodes on seed {args.seed}: runs the climb never saw, so the point it picked as the "
        "best of many noisy means is not flattered by the runs it was picked on.",
        "",
        f"| scheme | climbed to | evaluations | final (climbed, {args.runs} runs, +- s.e.) | "
        f"Table 2 parameters | final (Table 2, {args.runs} runs, +- s.e.) | within 1 s.e. or better | time to "
        "threshold (climbed / Table 2) | cost of the climb (env steps, sum of run wall times) |",
        "|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        "+- is one standard error of the mean over runs. The climb's own objective (a "
        f"{hc0['best_result']['runs']}-run mean) is noisy, so its path can stop at a point a 25-run experiment ranks "
        "differently.",
    ]
    if args.climb_seconds is not None:
        lines.append(f"\nWall time of the climbs: {args.climb_seconds / 60:.1f} min on "
                     f"{os.cpu_count()} cores.")
    (out / "tuning.md").write_text("\n".join(lines) + "\n")
    (out / "tuning.json").write_text(json.dumps(js, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
