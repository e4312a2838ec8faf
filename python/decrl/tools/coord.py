"""drl-coord: the coordinated DRL schemes (DRL-CA, DRL-CA-Inc, DRL-Lenient) beside DRL-Independent
and CRL, over several seeds.

    drl-coord OUT_DIR --table coordination.md

OUT_DIR is what tools/reproduce_coordination.sh writes: one experiment folder per variant,
OUT_DIR/{mcar3d,ballpush,dribbling}/seedN/NAME/ (train.lcmlog, policies/, manifest.json), and
the evaluations OUT_DIR/.../seedN/eval-NAME.lcmlog (older NAME.lcmlog files are read too). Each
training log is read on its own and named by its folder (drl-ca-boltzmann is drl-ca with the
authors' CA probabilities).

3-D mountain car, per seed and scheme: final performance (mean over runs of the last 100
episodes) by the paper's index (the mean of the agents' own returns for DRL) and by the
joint-goal return (-1 per step until both coordinates are at the goal; the same score for every
scheme), and the time to threshold (first episode whose run-averaged curve is >= -240.91) by
both. Then the mean over seeds and the verdict the comparison asks for: does a DRL variant reach
a joint-goal final at least CRL-5a's while reaching the threshold first?

Ball-pushing: % goals at the last training episode, time to 37.98 %, and the best policy's
greedy success with a 95 % Wilson interval.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from decrl import logs as drl_logs
from decrl import stats as drl_stats
from decrl.logs import LogError
from decrl import cli as drl_cli

MCAR_THR = -240.91
PUSH_THR = 37.98
ORDER = ["drl", "drl-ca", "drl-ca-boltzmann", "drl-ca-inc", "drl-ca-inc-boltzmann",
         "drl-lenient", "crl5", "crl9", "crl"]


def order_key(name):
    return (ORDER.index(name) if name in ORDER else 99, name)


def seed_dirs(root: Path):
    return sorted((d for d in root.glob("seed*") if d.is_dir()),
                  key=lambda d: int(d.name[4:]) if d.name[4:].isdigit() else 0)


def train_logs(d: Path):
    """(name, training log) of each experiment in a seed folder: experiment folders NAME/ with
    NAME/train.lcmlog (what reproduce_coordination.sh writes), or older NAME.lcmlog files."""
    found = {p.parent.name: p for p in d.glob("*/train.lcmlog")}
    for p in d.glob("*.lcmlog"):
        if not p.name.startswith("eval") and p.stem not in found:
            found[p.stem] = p
    return sorted(found.items(), key=lambda kv: order_key(kv[0]))


def load_one(path: Path):
    if path.stat().st_size == 0:
        # A training still running before its first run ended (or killed then): nothing yet.
        print(f"drl-coord: {path}: empty, left out", file=sys.stderr)
        return None
    data = drl_logs.load([str(path)])
    if len(data) != 1:
        raise LogError(f"{path}: holds {len(data)} schemes, expected one")
    return next(iter(data.values()))


def mcar_section(root: Path):
    rows = {}  # name -> list of (seed, final paper, final joint, ttt paper, ttt joint)
    for d in seed_dirs(root):
        for name, log in train_logs(d):
            s = load_one(log)
            if s is None:
                continue
            w = min(100, s.nepisodes)
            rows.setdefault(name, []).append((
                d.name[4:], s.paper_index[:, -w:].mean(), s.global_return[:, -w:].mean(),
                drl_stats.first_at_or_above(s.paper_index.mean(axis=0), MCAR_THR),
                drl_stats.first_at_or_above(s.global_return.mean(axis=0), MCAR_THR),
                s.nruns, s.nepisodes))
    if not rows:
        return [], {}
    lines = ["## 3-D mountain car", "",
             "| scheme | seed | runs x episodes | final, paper index | final, joint-goal return | "
             "time to threshold, paper index | time to threshold, joint-goal |",
             "|---|---|---|---|---|---|---|"]
    means = {}
    for name in sorted(rows, key=order_key):
        for seed, f, j, t, tj, nr, ne in rows[name]:
            lines.append(f"| {name} | {seed} | {nr} x {ne} | {f:.2f} | {j:.2f} | "
                         f"{t or 'not reached'} | {tj or 'not reached'} |")
    lines += ["", "Mean over seeds (a threshold not reached counts as the last episode + 1, "
              "so the mean is a lower bound then):", "",
              "| scheme | seeds | final, paper index (sd over seeds) | final, joint-goal return "
              "(sd) | time to threshold, paper index (range) | time to threshold, joint-goal "
              "(range) |", "|---|---|---|---|---|---|"]
    for name in sorted(rows, key=order_key):
        r = rows[name]
        ne = r[0][6]
        f = np.array([x[1] for x in r])
        j = np.array([x[2] for x in r])
        t = np.array([x[3] or ne + 1 for x in r], float)
        tj = np.array([x[4] or ne + 1 for x in r], float)
        sd = (lambda a: a.std(ddof=1) if len(a) > 1 else 0.0)
        means[name] = dict(final=f.mean(), joint=j.mean(), ttt=t.mean(), ttt_joint=tj.mean(),
                           by_seed={x[0]: (x[2], x[3] or ne + 1) for x in r}, n=len(r))
        lines.append(f"| {name} | {len(r)} | {f.mean():.2f} ({sd(f):.2f}) | {j.mean():.2f} "
                     f"({sd(j):.2f}) | {t.mean():.0f} ({t.min():.0f}-{t.max():.0f}) | "
                     f"{tj.mean():.0f} ({tj.min():.0f}-{tj.max():.0f}) |")
    ref = means.get("crl5")
    if ref:
        lines += ["", "Against CRL-5a, over the seeds both have: a DRL variant meets the bar if "
                  "its mean joint-goal final is at least CRL-5a's and its mean time to threshold "
                  "(paper index, as the paper measures DRL's lead) is below CRL-5a's.", "",
                  "| scheme | seeds compared | joint-goal final minus CRL-5a's (mean) | seeds "
                  "where it is >= CRL-5a's | time to threshold minus CRL-5a's (mean) | meets "
                  "the bar |", "|---|---|---|---|---|---|"]
        for name in sorted(means, key=order_key):
            if not name.startswith("drl"):
                continue
            m = means[name]
            common = sorted(set(m["by_seed"]) & set(ref["by_seed"]), key=int)
            if not common:
                continue
            dj = np.array([m["by_seed"][k][0] - ref["by_seed"][k][0] for k in common])
            dt = np.array([m["by_seed"][k][1] - ref["by_seed"][k][1] for k in common])
            ok = dj.mean() >= 0 and dt.mean() < 0
            lines.append(f"| {name} | {', '.join(common)} | {dj.mean():+.2f} | "
                         f"{int(np.sum(dj >= 0))} of {len(common)} | {dt.mean():+.0f} | "
                         f"{'yes' if ok else 'no'} |")
    return lines, means


def push_section(root: Path):
    rows = []
    for d in seed_dirs(root):
        for name, log in train_logs(d):
            s = load_one(log)
            if s is None:
                continue
            curve = s.paper_index.mean(axis=0)
            ev = d / f"eval-{name}.lcmlog"
            best = None
            if ev.exists():
                evs = [e for e in drl_logs.load_eval([str(ev)]) if e.policy >= 0]
                if evs:
                    best = evs[-1] if len(evs) == 1 else max(evs, key=lambda e: len(e.goal))
            rows.append((name, d.name[4:], s, curve, best))
    if not rows:
        return []
    lines = ["## Ball-pushing", "",
             "| scheme | seed | runs x episodes | % goals during training at the last episode "
             "(mean over runs) | first episode >= 37.98 % | best policy: goals / greedy "
             "episodes | % (95 % Wilson interval) |", "|---|---|---|---|---|---|---|"]
    for name, seed, s, curve, best in rows:
        t = drl_stats.first_at_or_above(curve, PUSH_THR)
        if best is not None:
            k, n = int(best.goal.sum()), len(best.goal)
            lo, hi = drl_stats.wilson_pct(k, n)
            bcell = f"{k} / {n} | {100 * k / n:.1f} ({lo:.1f}-{hi:.1f})"
        else:
            bcell = "not evaluated | -"
        lines.append(f"| {name} | {seed} | {s.nruns} x {s.nepisodes} | {curve[-1]:.2f} | "
                     f"{t or 'not reached'} | {bcell} |")
    lines += ["", "Best policy: drl-eval scores each run's final policy over 100 selection "
              "episodes, keeps the best, and runs it over 1000 new greedy episodes."]
    return lines


DRIB_FITNESS = 23.30  # the authors' DRL-Independent fitness, the time-to-threshold level


def eval_fitness(path: Path):
    """Greedy episodes of a drl-eval log: (goals, episodes, mean fitness) of the best policy
    (the most episodes, i.e. the final 1000-episode run) or of the random baseline."""
    drl = drl_logs.import_types()
    groups = {}
    for _, _, data in drl_logs.events(str(path), {drl_logs.constants().DRL_CHANNEL_EVAL}):
        m = drl.episode_t.decode(data)
        groups.setdefault(m.run, []).append(m)
    if not groups:
        return None
    eps = max(groups.values(), key=len)
    fit = [100.0 - m.global_return / m.steps for m in eps if m.steps > 0]
    return sum(m.goal for m in eps), len(eps), float(np.mean(fit))


def dribbling_section(root: Path):
    d = root / "seed1"
    if not d.is_dir():
        return []
    lines = ["## Ball-dribbling (three DRL agents, 17 actions each)", "",
             "| scheme | runs x episodes | fitness, last 30 % of episodes (lower better; mean "
             "over runs +- s.d.) | success, last 30 % | first episode with run-mean fitness <= "
             f"{DRIB_FITNESS} | Q cells (+ lenient temperatures) | env steps | compute, sum of "
             "runs | greedy best policy: success (95 % Wilson), fitness |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, log in train_logs(d):
        s = load_one(log)
        if s is None:
            continue
        w = max(1, int(round(0.3 * s.nepisodes)))
        fit_runs = 100.0 - s.paper_index[:, -w:].mean(axis=1)
        succ = 100.0 * s.goal[:, -w:].mean()
        curve = 100.0 - s.paper_index.mean(axis=0)
        hit = np.flatnonzero(curve <= DRIB_FITNESS)
        cells = s.runs_info[0].q_cells if s.runs_info else 0
        extra = f" (+ {cells})" if name == "drl-lenient" else ""
        steps = sum(r.env_steps for r in s.runs_info)
        secs = sum(r.wall_s for r in s.runs_info)
        ev = d / f"eval-{name}.lcmlog"
        try:
            e = eval_fitness(ev) if ev.exists() else None
        except LogError as ex:
            print(f"drl-coord: {ex}: left out", file=sys.stderr)
            e = None
        if e:
            lo, hi = drl_stats.wilson_pct(e[0], e[1])
            ecell = f"{e[0]} / {e[1]} = {100 * e[0] / e[1]:.1f} % ({lo:.1f}-{hi:.1f}), {e[2]:.2f}"
        else:
            ecell = "not evaluated"
        lines.append(f"| {name} | {s.nruns} x {s.nepisodes} | {fit_runs.mean():.2f} +- "
                     f"{fit_runs.std():.2f} | {succ:.1f} % | "
                     f"{int(hit[0]) + 1 if len(hit) else 'not reached'} | {cells}{extra} | "
                     f"{steps} | {secs:.1f} s | {ecell} |")
    ev = d / "eval-random.lcmlog"
    e = eval_fitness(ev) if ev.exists() else None
    if e:
        lo, hi = drl_stats.wilson_pct(e[0], e[1])
        lines.append(f"| random (17 x 17 x 17 uniform) | - | - | - | - | 0 | - | - | {e[0]} / "
                     f"{e[1]} = {100 * e[0] / e[1]:.1f} % ({lo:.1f}-{hi:.1f}), {e[2]:.2f} |")
    lines.append("| CRL over 17^3 = 4913 joint actions | not run | - | - | - | 4913 x 1053 = "
                 "5173389 (20.7 MB of float weights, as much again for traces, per run) | - | "
                 "- | - |")
    lines += ["", "Fitness = (100 - % of the maximum forward speed + % of steps with a fault) / "
              "2, the speed term 0 for a failed episode. The greedy columns: drl-eval scores "
              "each run's final policy over 100 selection episodes, keeps the best and runs it "
              "over 1000 new episodes (actuator noise on)."]
    return lines


@drl_cli.command("drl-coord")
def main(argv=None):
    ap = argparse.ArgumentParser(prog="drl-coord", description=__doc__.split("\n")[0])
    ap.add_argument("root", help="folder written by tools/reproduce_coordination.sh")
    ap.add_argument("--table", required=True, help="markdown file to write")
    args = ap.parse_args(argv)
    root = Path(args.root)
    try:
        mlines, _ = mcar_section(root / "mcar3d")
        plines = push_section(root / "ballpush")
        dlines = dribbling_section(root / "dribbling")
    except LogError as ex:
        print(f"drl-coord: {ex}", file=sys.stderr)
        return 1
    if not mlines and not plines and not dlines:
        print(f"drl-coord: {root}: no mcar3d/seedN or ballpush/seedN logs", file=sys.stderr)
        return 1
    text = "\n".join(["# Coordinated DRL schemes", ""] + mlines + [""] + plines + [""] +
                     dlines) + "\n"
    Path(args.table).parent.mkdir(parents=True, exist_ok=True)
    drl_cli.write_text(args.table, text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
