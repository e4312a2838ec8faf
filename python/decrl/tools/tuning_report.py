"""drl-tuning-report: where the hill climbs and model-based searches of
tools/reproduce_tuning.sh ended, against the paper's Table 2 parameters, on fresh seeds.

    drl-tuning-report OUT [--runs 25] [--episodes 300] [--seed S] [--jobs N] [--climb-seconds S]
                      [--optimize-seconds S]

OUT holds one drl-sweep hillclimb folder per scheme (OUT/drl, OUT/crl5, OUT/crl9) and one
drl-sweep optimize folder per scheme (OUT/opt-drl, OUT/opt-crl5, OUT/opt-crl9); either may be
missing. For a search: its best point (the best trial by the search's own score, as the study
re-evaluated it on its final seeds, which the search never used: best.json's "final", or for a
study stopped early final.json from drl-sweep final) against
Table 2's point trained
on the same seeds with the same runs (OUT/final/SCHEME-table2-fresh/seedS), pooled: within one
standard error of Table 2's or better. For a climb: trains the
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


# what a finished climb's hillclimb.json holds that the report reads
CLIMB_KEYS = ("best", "best_result", "evaluations", "rounds", "sweeps", "env_steps",
              "training_wall_s_sum_of_runs")


def read_json(path):
    """path's JSON, or None when it cannot be read or parsed (a file cut short)."""
    try:
        return json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return None


def train(folder, scheme, point, runs, episodes, seed, jobs):
    args = ["--problem", "mcar3d", "--scheme", scheme, "--runs", str(runs), "--episodes",
            str(episodes), "--seed", str(seed), "--quiet"]
    for k, v in point.items():
        args += [f"--{k}", f"{v:g}"]
    m = read_json(folder / "manifest.json")
    if isinstance(m, dict):
        cmd = [c for c in m.get("command", [])[1:]]
        if m.get("status") == "complete" and cmd[:len(args)] == args:
            return
    exe = drl_cli.program("drl-train")
    r = subprocess.run([str(exe), *args, "--jobs", str(jobs), "--out", str(folder),
                        "--overwrite"], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                       text=True)
    if r.returncode != 0:
        last = (r.stderr.strip().splitlines() or [f"exit {r.returncode}"])[-1]
        raise RuntimeError(f"training {folder} failed: {last}")


@drl_cli.command("drl-tuning-report")
def main(argv=None):
    ap = argparse.ArgumentParser(prog="drl-tuning-report", description=__doc__.split("\n")[0])
    ap.add_argument("out")
    ap.add_argument("--runs", type=drl_cli.int_in(1, 1000000), default=25,
                    help="runs of each climb's final experiments (default 25; a study's "
                    "come from its spec: final_runs)")
    ap.add_argument("--episodes", type=drl_cli.int_in(1, 100000000), default=300,
                    help="episodes of the climbs' final experiments (default 300)")
    ap.add_argument("--seed", type=drl_cli.int_in(0, 2**64 - 1), default=None,
                    help="seed of the final experiments (default: the one after the climbs' "
                    "last seed)")
    ap.add_argument("--jobs", type=drl_cli.int_in(1, 4096), default=os.cpu_count() or 1)
    ap.add_argument("--climb-seconds", type=drl_cli.float_in(0.0, 1e9), default=None)
    ap.add_argument("--optimize-seconds", type=drl_cli.float_in(0.0, 1e9), default=None)
    args = ap.parse_args(argv)
    try:
        return report(args)
    except RuntimeError as ex:
        print(f"drl-tuning-report: {ex}", file=sys.stderr)
        return 1


def report(args):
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
            if (out / scheme).exists():
                print(f"drl-tuning-report: {f} missing: {scheme} not climbed (yet); left out",
                      file=sys.stderr)
                rows.append(f"| {LABEL[scheme]} | not climbed | | | | | | | |")
            continue
        hc = read_json(f)
        missing = [k for k in CLIMB_KEYS if not isinstance(hc, dict) or k not in hc]
        if missing:
            print(f"drl-tuning-report: {f}: " + ("not readable JSON" if hc is None else
                  "not a finished climb's record (no " + ", ".join(missing) + ")")
                  + f"; {scheme}'s climb left out (drl-sweep hillclimb writes it again)",
                  file=sys.stderr)
            rows.append(f"| {LABEL[scheme]} | record not readable | | | | | | | |")
            continue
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
    opt_lines, opt_js = optimize_section(out, args)
    if not js and not opt_js:
        print("drl-tuning-report: no finished climb or search in " + str(out), file=sys.stderr)
        return 1
    if not js:
        return write_report(out, args, [], {}, opt_lines, opt_js)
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
    return write_report(out, args, lines, js, opt_lines, opt_js)


def write_report(out, args, lines, js, opt_lines, opt_js):
    if opt_lines:
        lines = lines + ([""] if lines else []) + opt_lines
    if opt_js:
        js = dict(js, optimize=opt_js)
    drl_cli.write_text(out / "tuning.md", "\n".join(lines) + "\n")
    drl_cli.write_text(out / "tuning.json", json.dumps(js, indent=1) + "\n")
    return 0


def best_fresh(final_rows):
    """Of the re-evaluated points (in the search's order, best first, or, when they were
    validated, in the validation seeds' order), the first whose re-evaluation finished: the
    search's own choice or the validation's, never the best on the fresh seeds (that would
    select on them too). None if none finished."""
    return next((r for r in final_rows if r.get("status") == "ok"), None)


def trials_text(best):
    want = best.get("trials_wanted", best["trials"])
    return (f"{best['trials']} trials" if best["trials"] >= want else
            f"{best['trials']} of {want} trials (stopped early)")


def optimize_section(out, args):
    """The model-based searches' table (markdown lines) and JSON, [] and {} without any."""
    rows, js = [], {}
    for scheme in TABLE2:
        folder = out / f"opt-{scheme}"
        try:
            best = json.loads((folder / "best.json").read_text())
            spec = json.loads((folder / "spec.json").read_text())
        except (OSError, ValueError):
            continue
        finals = best.get("final")
        vseeds = spec.get("validation_seeds")
        if (folder / "final.json").exists():  # drl-sweep final: after a stop, or validated
            fj = read_json(folder / "final.json")
            if not isinstance(fj, dict):
                print(f"drl-tuning-report: {folder / 'final.json'}: not readable JSON; left "
                      "out (drl-sweep final writes it again)", file=sys.stderr)
                fj = {}
            if not finals or fj.get("validation_seeds"):
                finals, vseeds = fj.get("final"), fj.get("validation_seeds") or vseeds
        pick = best_fresh(finals or [])
        if pick is None:
            print(f"drl-tuning-report: {folder}: no re-evaluated point (final_top = 0, or the "
                  "search has not finished: drl-sweep final re-evaluates a stopped one); left "
                  "out", file=sys.stderr)
            continue
        params = best["best_params"]
        point = {q["name"]: pick[q["name"]] for q in spec["params"]}
        fseeds, fruns = spec["final_seeds"], spec["final_runs"]
        t2folders = []
        for seed in fseeds:
            f = out / "final" / f"{scheme}-table2-fresh" / f"seed{seed}"
            train(f, scheme, TABLE2[scheme], fruns, spec["episodes"], seed, args.jobs)
            t2folders.append(f)
        t2 = drl_logs.summarise_group(drl_logs.load(t2folders)[("mcar3d", scheme)])
        ok = pick["fresh_final_index"] >= t2["final_index"] - t2["final_index_se"]
        js[scheme] = dict(search=best, picked=pick, table2_fresh=t2,
                          within_one_se_or_better=ok)
        pt = ", ".join(f"{k} {v:.3g}" for k, v in point.items())
        if pick.get("validation_status") == "ok":
            pt += (f" (trial {pick['trial']}, best of {len(finals)} on seeds "
                   f"{', '.join(map(str, vseeds or []))}: {float(pick['validation_score']):.2f})")
        else:
            pt += f" (trial {pick['trial']})"
        top = ", ".join(f"{k} {v:.3g}" for k, v in params.items())
        rows.append(
            f"| {LABEL[scheme]} | {spec['sampler']} (seed {spec['sampler_seed']}), "
            f"{trials_text(best)} ({best['failed']} failed"
            + (f", {best['pruned']} pruned after {spec['prune_runs']} runs"
               if best.get("pruned") else "")
            + f") | {top} ({best['best_score']:.2f}) | "
            f"{pt} | {pick['fresh_final_index']:.2f} +- {pick['fresh_final_index_se']:.2f} | "
            f"{t2['final_index']:.2f} +- {t2['final_index_se']:.2f} | {'yes' if ok else 'no'} | "
            f"{pick['fresh_ttt_index'] or 'not reached'} / {t2['ttt_index'] or 'not reached'} | "
            f"{best['env_steps'] / 1e6:.0f} M steps, {best['training_wall_s_sum_of_runs'] / 60:.0f} "
            f"min of run time, {best['cpu_s'] / 60:.0f} CPU min |")
    if not rows:
        return [], {}
    spec0 = json.loads((out / f"opt-{next(iter(js))}" / "spec.json").read_text())
    nfresh = len(spec0["final_seeds"]) * spec0["final_runs"]
    lines = [
        "# Model-based search (drl-sweep optimize) from the same bad start",
        "",
        f"Each trial is {spec0['runs']} runs x {spec0['episodes']} episodes on seed(s) "
        f"{', '.join(map(str, spec0['seeds']))}, the objective the final performance by the "
        "paper's index (mean of the last 100 episodes); trial 0 is the climbs' start. After the "
        f"search its best {spec0['final_top']} distinct points are trained again on seeds "
        f"{', '.join(map(str, spec0['final_seeds']))} ({nfresh} runs, seeds the search never "
        "used); the first of them, the search's own choice, is compared with Table 2's point "
        "trained on the same seeds. Where the study was validated, its pick is instead the best "
        "of those points on validation seeds (neither the search's nor the fresh ones).",
        "",
        f"| scheme | sampler, trials | search's best (its own score) | the pick | "
        f"final, fresh seeds ({nfresh} runs, +- s.e.) | Table 2 parameters, same seeds | within 1 "
        "s.e. of Table 2 or better | time to threshold (found / Table 2) | cost of the search |",
        "|---|---|---|---|---|---|---|---|---|",
        *rows,
        "",
        "The search's own score of its best trial is the maximum of many noisy means and is "
        "biased upwards; only the fresh-seed columns are results (the other re-evaluated "
        "points are in each search's final.csv).",
    ]
    if args.optimize_seconds is not None:
        lines.append(f"\nWall time of the searches: {args.optimize_seconds / 60:.1f} min on "
                     f"{os.cpu_count()} cores.")
    return lines, js


if __name__ == "__main__":
    sys.exit(main())
