"""drl-plot: learning curves and result tables from drl-train's LCM logs.

    drl-plot LOG_OR_EXPERIMENT [...] --png FIG.png --table TABLE.md

Reads every DRL_EPISODE / DRL_RUN message of the logs (or of drl-train --out experiment
folders) and groups runs by (configuration hash, seed, run): the same configuration trained
with several seeds pools into one curve and one row; another configuration (say another
alpha) is its own curve and row, labelled by what differs. Writes a learning-curve figure
(mean over runs with a 95 % bootstrap band, or the paper's +- 1 s.d. with --band sd; time to
threshold and the paper's values marked; PNG at 200 dpi and a PDF beside it) and a markdown
table (as Table 2 / Table 3) with the paper's values beside ours, plus the same numbers as
JSON beside the table. Any number of runs and episodes.
"""
from __future__ import annotations


import argparse
import json
import math
import sys
import textwrap
from pathlib import Path

import numpy as np

from decrl import logs as drl_logs
from decrl import stats as drl_stats
from decrl.labels import COLOURS, ORDER, PAPER, label
from decrl.logs import LogError
from decrl import cli as drl_cli

def glabel(g):
    """A group's name: the scheme's, plus what sets it apart from other configurations."""
    suf = g.suffix()
    return label(g.problem, g.scheme) + (f" ({suf})" if suf else "")


THRESHOLD_ORIGIN = {
    "mcar3d": "the paper's threshold: CRL-9a's final performance in Table 2",
    "ballpush": "the paper's threshold for % of scored goals",
}


def fmt(v, digits=2):
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "n/a"
    return f"{v:.{digits}f}" if isinstance(v, float) else str(v)


def run_finals(curves, window):
    return curves[:, -window:].mean(axis=1)


# The mountain car's y ticks on its symlog axis (returns run from -5000 up to about -100).
SYMLOG_TICKS = (-5000, -3000, -2000, -1000, -500, -300, -200, -100)


BOOT_SEED = 20211206  # the bootstrap's seed: every table's intervals are reproducible


def per_run_scores(g, problem, attr="paper_index"):
    """The per-run score the aggregate statistics are taken over: the mean over the
    authors' final window for the mountain car, the last episode's value for ball pushing."""
    y = getattr(g, attr)
    return y[:, -1] if problem == "ballpush" else drl_stats.authors_window_finals(y)


def reference_drl(groups):
    """The DRL group the probabilities of improvement are of: the only DRL configuration, or
    among several the paper's (the one that does not carry a parameter its siblings set, such
    as --reward shared), if exactly one is."""
    drl = [g for g in groups if g.scheme == "drl"]
    if len(drl) == 1 or not drl:
        return drl[0] if drl else None
    plain = [g for g in drl if not g.differs or all(v is None for v in g.differs.values())]
    return plain[0] if len(plain) == 1 else None


def aggregates(groups, problem):
    """IQM with its stratified-bootstrap 95 % interval (strata: the seeds pooled in a group)
    and the probability of improvement of DRL over every other scheme with its interval, per
    group (a list of dicts, same order), on the paper index and, for the mountain car, on the
    joint-goal return."""
    attrs = ["paper_index"] + (["global_return"] if problem == "mcar3d" else [])
    drl = reference_drl(groups)
    out = []
    for g in groups:
        d = {}
        for attr in attrs:
            x = per_run_scores(g, problem, attr)
            m, lo, hi = drl_stats.iqm_ci(x, strata=g.seeds, seed=BOOT_SEED)
            d[attr] = dict(iqm=m, iqm_ci95=[lo, hi])
            if drl is not None and g is not drl:
                p, plo, phi = drl_stats.prob_improvement_ci(
                    per_run_scores(drl, problem, attr), x, drl.seeds, g.seeds, seed=BOOT_SEED)
                d[attr].update(p_drl_better=p, p_drl_better_ci95=[plo, phi])
        out.append(d)
    return out


def ci_cell(d, key, digits=2):
    if key not in d:
        return "-"
    lo, hi = d[key + "_ci95"]
    return f"{d[key]:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]"


def plot_curves(groups, png, problem, band="bootstrap"):
    """Writes figure_curves' figure as png (200 dpi) and the same figure as PDF beside it."""
    import matplotlib.pyplot as plt
    fig = figure_curves(groups, problem, band)
    Path(png).parent.mkdir(parents=True, exist_ok=True)
    drl_cli.savefig(fig, png, dpi=200)
    drl_cli.savefig(fig, Path(png).with_suffix(".pdf"))
    plt.close(fig)


def figure_curves(groups, problem, band="bootstrap"):
    """Learning curves: mean over runs with a 95 % bootstrap band (band='bootstrap') or the
    paper's +- 1 s.d. (band='sd'); the whole y range (symlog for the mountain car's returns);
    each scheme's time to threshold marked; the paper's final performance and time to
    threshold marked as open symbols where they fall inside the episodes plotted, and the
    title names only the marks that are drawn. Returns the matplotlib figure."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FixedLocator, FuncFormatter, MaxNLocator, NullLocator

    joint = problem == "mcar3d"
    fig, axes = plt.subplots(1, 2 if joint else 1, figsize=(13 if joint else 7.5, 5.2),
                             squeeze=False)
    panels = [("paper_index", "paper's performance index")]
    if joint:
        panels.append(("global_return", "joint-goal return (how CRL is scored)"))
    thr = PAPER.get(problem, {}).get("threshold")
    cycle = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    drawn = set()  # which of the paper's marks fall inside the plotted episodes
    for ax, (attr, title) in zip(axes[0], panels):
        for k, g in enumerate(groups):
            y = getattr(g, attr)
            mean = y.mean(axis=0)
            if band == "sd":
                lo, hi = mean - y.std(axis=0), mean + y.std(axis=0)
            else:
                lo, hi = drl_stats.bootstrap_band(y, n_boot=2000)
            ep = np.arange(1, g.nepisodes + 1)
            c = COLOURS.get(g.scheme) if not g.differs else cycle[k % len(cycle)]
            ax.plot(ep, mean, color=c, lw=1.4, label=f"{glabel(g)} ({g.nruns} runs)")
            ax.fill_between(ep, lo, hi, color=c, alpha=0.2, lw=0)
            if thr is not None:
                t = drl_stats.first_at_or_above(mean, thr)
                if t is not None:
                    ax.axvline(t, color=c, ls=":", lw=1.0)
                    ax.plot([t], [thr], "o", color=c, ms=5)
            if attr == "paper_index" and not g.differs:
                p = PAPER.get(problem, {}).get(g.scheme, {})
                if p.get("ttt") is not None and thr is not None and p["ttt"] <= g.nepisodes:
                    ax.plot([p["ttt"]], [thr], marker="v", mfc="none", mec=c, ms=8, ls="none")
                    drawn.add("open triangle")
                if p.get("final") is not None and problem == "mcar3d" and g.nepisodes >= 100:
                    w = drl_stats.final_window(g.nepisodes)
                    ax.plot([g.nepisodes - w + 1, g.nepisodes], [p["final"]] * 2, color=c,
                            ls="--", lw=1.0)
                    drawn.add("dashed segment")
        if thr is not None:
            ax.axhline(thr, color="grey", ls="--", lw=0.8,
                       label=f"threshold {thr} ({THRESHOLD_ORIGIN.get(problem, '')})")
        ax.set_xlabel("episode")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.set_title(title)
        ax.grid(alpha=0.3, which="both")
        if problem == "mcar3d":
            ax.set_ylabel("return per episode (symlog scale: the whole range)")
            ax.set_yscale("symlog", linthresh=100)
            lo_all = min(float(getattr(g, attr).mean(axis=0).min()) for g in groups)
            bottom = min(lo_all * 1.1, -1000)
            ax.set_ylim(bottom, -100)
            # Plain numbers at a readable spacing: symlog's own locator labels only the
            # decades, two labels over the whole range.
            ax.yaxis.set_major_locator(FixedLocator(
                [v for v in SYMLOG_TICKS if v >= bottom]))
            ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
            ax.yaxis.set_minor_locator(NullLocator())
        elif problem == "ballpush":
            ax.set_ylabel("% of scored goals so far")
            ax.set_ylim(0, 100)
        ax.legend(loc="best", fontsize=7)
    what = ("95 % bootstrap band of the mean" if band != "sd" else "+- 1 s.d. over runs")
    marks = " and ".join(m for m in ("open triangle", "dashed segment") if m in drawn)
    title = ({"mcar3d": "3-D mountain car: learning evolution",
              "ballpush": "Ball-pushing: learning evolution"}.get(problem, problem)
             + f" (mean over runs, {what}; dotted: time to threshold"
             + (f"; {marks}: the paper's" if marks else "") + ")")
    # Wrapped to the figure's width (about 1.3 characters per point of width at 9 pt).
    fig.suptitle("\n".join(textwrap.wrap(title, int(fig.get_figwidth() * 72 / 5.6))),
                 fontsize=9)
    fig.tight_layout()
    return fig


def costs(group, paper):
    """Q memory cells of one run, the compute time summed over runs (s) and the paper's time."""
    info = group.runs_info
    cells = info[0].q_cells if info else None
    secs = sum(r.wall_s for r in info) if info else None
    return cells, secs, f"{paper['hours']} h" if paper.get("hours") else "n/a"


def table_mcar3d(groups):
    thr = PAPER["mcar3d"]["threshold"]
    lines = drl_stats.md_head(
        "scheme", "parameters", "runs x episodes",
        "final perf., paper index, authors' window (ours +- s.e.)", "paper",
        "final perf., paper index, last 100 (ours +- s.e.)",
        "final perf., joint-goal return, authors' window / last 100",
        "IQM, paper index [95 % CI]", "P(DRL better), paper index [95 % CI]",
        "IQM, joint-goal [95 % CI]", "P(DRL better), joint-goal [95 % CI]",
        "time to threshold, paper index (first / second)", "paper",
        "time to threshold, joint-goal", "Q memory cells (ours / paper)",
        "compute time, sum of runs (ours / paper)", "env steps per run (ours / authors')")
    agg = aggregates(groups, "mcar3d")
    for s, a in zip(groups, agg):
        p = PAPER["mcar3d"].get(s.scheme, {})
        w = drl_stats.final_window(s.nepisodes)
        afin = drl_stats.authors_window_finals(s.paper_index)
        ajfin = drl_stats.authors_window_finals(s.global_return)
        fin = run_finals(s.paper_index, w)
        jfin = run_finals(s.global_return, w)
        mean_curve = s.paper_index.mean(axis=0)
        joint_curve = s.global_return.mean(axis=0)
        aw = math.ceil(0.7 * s.nepisodes)  # authors: episodes ceil(0.7E)..E, 1-based
        authors = mean_curve[aw - 1:].mean()
        params = s.params()
        par = (f"alpha {params.get('alpha', float('nan')):g}, lambda "
               f"{params.get('lambda', float('nan')):g}, epsilon "
               f"{params.get('epsilon0', float('nan')):g}") if params else p.get("params", "")
        cells, secs, paper_time = costs(s, p)
        first = drl_stats.first_at_or_above(mean_curve, thr, 1)
        second = drl_stats.first_at_or_above(mean_curve, thr, 2)
        jfirst = drl_stats.first_at_or_above(joint_curve, thr, 1)
        se = drl_stats.mean_se(fin)[1]
        steps = (sum(r.env_steps for r in s.runs_info) / len(s.runs_info)
                 if s.runs_info else None)
        steps_txt = (f"{steps / 1e3:.1f} k / " if steps is not None else "n/a / ") + (
            f"{p['steps'] / 1e3:.1f} k" if p.get("steps") else "n/a")
        lines.append(
            f"| {glabel(s)} | {par} | {s.nruns} x {s.nepisodes}{seeds_note(s)} | "
            f"{authors:.2f} +- {drl_stats.mean_se(afin)[1]:.2f} | "
            f"{fmt(p.get('final'))}{paper_se(p)} | "
            f"{fin.mean():.2f} +- {se:.2f} (median run {np.median(fin):.2f}) | "
            f"{ajfin.mean():.2f} / {jfin.mean():.2f} | "
            f"{ci_cell(a['paper_index'], 'iqm')} | {ci_cell(a['paper_index'], 'p_drl_better')} | "
            f"{ci_cell(a['global_return'], 'iqm')} | "
            f"{ci_cell(a['global_return'], 'p_drl_better')} | "
            f"{fmt(first)} / {fmt(second)} | {fmt(p.get('ttt'))} | "
            f"{fmt(jfirst)} | {fmt(cells)} / {fmt(p.get('cells'))} | "
            f"{fmt(secs, 1) + ' s' if secs is not None else 'n/a'} / {paper_time} | "
            f"{steps_txt} |")
    lines += [
        "",
        f"Final performance, *authors' window*: the mean of the run-averaged curve over "
        f"episodes {aw}..{s.nepisodes} (ceil(0.7 E)..E), which is what the authors' code "
        "computes and what produced Table 2's numbers (over their 24 saved runs; the paper's own "
        "standard error is given beside its value where known); *last 100*: the mean over runs of "
        f"the mean return of the last {w} episodes, the definition the paper's text gives. "
        "IQM: the interquartile mean of the per-run authors'-window scores (the mean of the "
        "middle half of the runs); P(DRL better): the probability that a DRL run scores above "
        "a run of this row's scheme (ties count one half; 0.5 is no difference); both with "
        "95 % percentile intervals of a bootstrap over runs stratified by seed (2000 resamples, "
        f"seed {BOOT_SEED}: the same data always give the same intervals). Time to "
        f"threshold: the first (and second) episode whose mean over runs is >= {thr} "
        f"({THRESHOLD_ORIGIN['mcar3d']}). +- is one standard error of the mean over runs "
        "(the whole table). Runs are pooled by (configuration hash, seed, run). "
        "Environment steps per run: the mean over runs of the steps a run took (all its "
        "episodes); the authors' figures are the means of the step counts in their own saved "
        "runs of this experiment (about 119.8 k, 148.5 k and 205.3 k; the paper gives none): "
        "they check that both implementations learn at the same pace, not only to the same end.",
        "",
        "The paper scores DRL by the **mean of the two agents' own returns** (each agent stops "
        "paying -1 once its own coordinate is past 0.5) and CRL by the episode return. The DRL "
        "index is never below the joint-goal return, so comparing it against CRL flatters DRL; "
        "the *joint-goal return* columns score every scheme the same way (-1 per step until "
        "both coordinates are at the goal) and are the fair comparison.",
    ]
    return "\n".join(lines) + "\n"


def paper_se(p):
    return f" +- {p['final_se']:.2f}" if p.get("final_se") else ""


def seeds_note(g):
    seeds = sorted(set(int(x) for x in g.seeds))
    return f" (seeds {', '.join(map(str, seeds))})" if len(seeds) > 1 else ""


def table_ballpush(groups, evals=()):
    thr = PAPER["ballpush"]["threshold"]
    best = {e.scheme: e for e in evals if e.policy >= 0}
    rand = {e.scheme: e for e in evals if e.policy < 0}
    lines = drl_stats.md_head(
        "scheme", "parameters", "runs x episodes",
        "final perf. sim: best policy, % goals over greedy episodes (ours +- s.e.)", "paper sim",
        "paper real", "% goals during training at the last episode (ours +- s.e.)",
        "IQM of the same [95 % CI]", "P(DRL better), same [95 % CI]",
        "time to threshold (ours / paper)", "Q memory cells (ours / paper)",
        "compute time, sum of runs (ours / paper)")
    agg = aggregates(groups, "ballpush")
    for s, a in zip(groups, agg):
        p = PAPER["ballpush"].get(s.scheme, {})
        curve = s.paper_index.mean(axis=0)
        last = s.paper_index[:, -1]
        params = s.params()
        par = (f"alpha {params.get('alpha', float('nan')):g}, lambda "
               f"{params.get('lambda', float('nan')):g}, tau0 {params.get('tau0', float('nan')):g}"
               f", dec {params.get('tau_dec', float('nan')):g}") if params else p.get("params", "")
        cells, secs, paper_time = costs(s, p)
        b = best.get(s.scheme)
        bcell = (f"{b.percent:.2f} [{wilson_pct(b)}] ({len(b.goal)} episodes, run {b.policy})"
                 if b else "not evaluated")
        lines.append(
            f"| {glabel(s)} | {par} | {s.nruns} x {s.nepisodes}{seeds_note(s)} | {bcell} | "
            f"{fmt(p.get('final'))} | {fmt(p.get('real'))} | "
            f"{last.mean():.2f} +- {drl_stats.mean_se(last)[1]:.2f} | "
            f"{ci_cell(a['paper_index'], 'iqm')} | {ci_cell(a['paper_index'], 'p_drl_better')} | "
            f"{fmt(drl_stats.first_at_or_above(curve, thr))} / {fmt(p.get('ttt'))} | "
            f"{fmt(cells)} / {fmt(p.get('cells'))} | "
            f"{fmt(secs, 1) + ' s' if secs is not None else 'n/a'} / {paper_time} |")
    for scheme, r in sorted(rand.items()):
        lines.append(f"| random ({label('ballpush', scheme)} actions) | uniform random actions | "
                     f"- | {r.percent:.2f} [{wilson_pct(r)}] ({len(r.goal)} episodes) | - | - | "
                     "- | - | - | - | - | - |")
    lines += ["", "Final performance (sim): the best of the runs' final policies, chosen by a "
              "greedy score over separate selection episodes, then run greedily over new "
              "episodes (drl-eval). Training index: % of episodes so far that scored, per run, "
              f"averaged over runs; time to threshold: the first episode whose mean is >= {thr} "
              "%. *Paper real*: 7 start poses x 10 trials on the physical robot (not simulated "
              "here; see results/hil/). Success rates over greedy episodes carry their 95 % "
              "Wilson interval in brackets; the training column's +- is one standard error of "
              "the mean over runs. IQM: the interquartile mean over runs of the training "
              "index at the last episode; P(DRL better): the probability that a DRL run ends "
              "above a run of this row's scheme (ties one half); both with 95 % percentile "
              "intervals of a bootstrap over runs stratified by seed (2000 resamples, seed "
              f"{BOOT_SEED})."]
    return "\n".join(lines) + "\n"


def wilson_pct(e):
    lo, hi = drl_stats.wilson_pct(int(e.goal.sum()), len(e.goal))
    return f"{lo:.1f}-{hi:.1f}"


def authors_json(g, problem):
    if problem != "mcar3d":
        return {}
    f = drl_stats.authors_window_finals(g.paper_index)
    j = drl_stats.authors_window_finals(g.global_return)
    return dict(authors_window=[drl_stats.authors_window_start(g.nepisodes), g.nepisodes],
                final_index_authors=float(f.mean()), final_index_authors_se=drl_stats.mean_se(f)[1],
                final_joint_authors=float(j.mean()), final_joint_authors_se=drl_stats.mean_se(j)[1])


def summary_json(groups, evals=()):
    """The numbers of the table as JSON-ready dicts (one per group, then the evaluations)."""
    problem = groups[0].problem if groups else ""
    agg = aggregates(groups, problem) if problem in ("mcar3d", "ballpush") else [{}] * len(groups)
    out = {"groups": [dict(drl_logs.summarise_group(g), label=glabel(g), aggregate=a,
                           **authors_json(g, problem))
                      for g, a in zip(groups, agg)],
           "evaluations": [], "bootstrap": dict(resamples=2000, seed=BOOT_SEED,
                                                 strata="seed", interval="percentile 95 %")}
    for e in evals:
        k = int(e.goal.sum())
        lo, hi = drl_stats.wilson(k, len(e.goal))
        out["evaluations"].append(dict(problem=e.problem, scheme=e.scheme, policy=e.policy,
                                       goals=k, episodes=len(e.goal), percent=e.percent,
                                       wilson95=[100 * lo, 100 * hi]))
    return out


def generic_table(groups):
    lines = drl_stats.md_head("problem", "scheme", "runs x episodes",
                              "final (last 100, paper index)")
    for s in groups:
        fin = run_finals(s.paper_index, drl_stats.final_window(s.nepisodes)).mean()
        lines.append(f"| {s.problem} | {s.scheme} | {s.nruns} x {s.nepisodes} | {fin:.2f} |")
    return "\n".join(lines) + "\n"


def profile_figure(groups, png, problem):
    from decrl.profiles import plot_profiles
    what = ("last episode's % of scored goals" if problem == "ballpush"
            else "final performance, authors' window")
    panels = [(f"{what}, paper index", lambda g: per_run_scores(g, problem))]
    if problem == "mcar3d":
        panels.append((f"{what}, joint-goal return",
                       lambda g: per_run_scores(g, problem, "global_return")))
    cycle = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
    place = {id(g): k for k, g in enumerate(groups)}  # groups hold arrays: no == on them
    plot_profiles(groups, png, panels, glabel,
                  lambda g: (COLOURS.get(g.scheme) if not g.differs
                             else cycle[place[id(g)] % len(cycle)]),
                  seed=BOOT_SEED)


@drl_cli.command("drl-plot")
def main(argv=None):
    ap = argparse.ArgumentParser(
        prog="drl-plot",
        description="Learning curves (PNG) and result tables (markdown) from drl-train LCM logs.")
    ap.add_argument("logs", nargs="+", metavar="LOG_OR_EXPERIMENT",
                    help="LCM logs written by drl-train, or its --out experiment folders")
    ap.add_argument("--band", choices=("bootstrap", "sd"), default="bootstrap",
                    help="around the mean curve: 95 %% bootstrap band (default) or the "
                         "paper's +- 1 standard deviation")
    ap.add_argument("--png", help="learning-curve figure to write")
    ap.add_argument("--table", help="markdown table to write")
    ap.add_argument("--profile", metavar="FIG.png",
                    help="performance profiles to write: fraction of runs above each final "
                         "score, per scheme, with 95 %% bootstrap bands")
    ap.add_argument("--eval", nargs="+", default=[], metavar="LOG",
                    help="drl-eval logs (greedy evaluations) for the final-performance column")
    ap.add_argument("--print", action="store_true", help="also print the table")
    args = ap.parse_args(argv)
    pdf = lambda png: str(Path(png).with_suffix(".pdf")) if png else None  # noqa: E731
    drl_cli.refuse_inputs_as_outputs(
        {"--png": args.png, "--png (its PDF)": pdf(args.png), "--table": args.table,
         "--profile": args.profile, "--profile (its PDF)": pdf(args.profile)},
        [*args.logs, *(args.eval or [])])
    if not args.png and not args.table and not args.profile:
        ap.error("nothing to do: give --png, --table and/or --profile")
    try:
        data = drl_logs.load(args.logs)
        evals = drl_logs.load_eval(args.eval) if args.eval else []
        for opt in ("png", "table", "profile"):
            if getattr(args, opt):
                drl_cli.output_file("drl-plot", f"--{opt}", getattr(args, opt))
    except (LogError, OSError) as ex:
        print(f"drl-plot: {ex}", file=sys.stderr)
        return 1
    problems = sorted({k[0] for k in data})
    if len(problems) != 1:
        print(f"drl-plot: the logs mix problems ({', '.join(problems)}); plot one problem at "
              "a time", file=sys.stderr)
        return 1
    problem = problems[0]
    other = sorted({e.problem for e in evals} - {problem})
    if other:
        print(f"drl-plot: --eval: the evaluation logs are of {', '.join(other)}, the training "
              f"logs of {problem}: give the evaluations of the same problem", file=sys.stderr)
        return 1
    order = ORDER.get(problem, [])
    groups = sorted(data.values(),
                    key=lambda s: (order.index(s.scheme) if s.scheme in order else 99, s.scheme,
                                   s.suffix()))
    if args.png:
        plot_curves(groups, args.png, problem, args.band)
    if args.profile:
        profile_figure(groups, args.profile, problem)
    if args.table:
        if problem == "ballpush":
            text = table_ballpush(groups, evals)
        elif problem == "mcar3d":
            text = table_mcar3d(groups)
        else:
            text = generic_table(groups)
        Path(args.table).parent.mkdir(parents=True, exist_ok=True)
        drl_cli.write_text(args.table, text)
        drl_cli.write_text(Path(args.table).with_suffix(".json"),
                           json.dumps(summary_json(groups, evals), indent=1) + "\n")
        if args.print:
            print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
