#!/usr/bin/env python3
"""drl_logs: reading the project's LCM logs, as a library and as a command.

As a library: drl-train's and drl-eval's logs into numpy arrays (``load``, ``load_eval``,
``load_trajectories``). As a command:

    drl_logs.py summary LOG [LOG ...]    channels, message counts, time span, training runs,
                                         their configurations, evaluations

The generated Python message classes (package ``drl``) live in the build tree
(``build/lcmtypes/python``, made by lcm-gen at build time); ``import_types`` finds them
through $DRL_BUILD or the ``build/`` folder beside this repository's tools/.
"""
from __future__ import annotations

import sys as _sys
from pathlib import Path as _Path

_sys.path.insert(0, str(_Path(__file__).resolve().parent))
import drl_cli  # noqa: E402  (first: re-runs the tool in .venv when started by another Python)

drl_cli.in_venv()

import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

LCM_SYNC = b"\xed\xa1\xda\x01"  # every LCM log event starts with this sync word


class LogError(Exception):
    """A log that cannot be used, with a message naming the file and the problem."""


def import_types():
    """Imports and returns the generated ``drl`` package."""
    build = os.environ.get("DRL_BUILD") or str(Path(__file__).resolve().parent.parent / "build")
    gen = Path(build) / "lcmtypes" / "python"
    if not (gen / "drl" / "__init__.py").exists():
        raise LogError(f"generated LCM types not found in {gen}: run 'make' first "
                       "(or set DRL_BUILD to the build directory)")
    if str(gen) not in sys.path:
        sys.path.insert(0, str(gen))
    import drl  # noqa: E402  (generated at build time)
    return drl


def check_lcm_log(path: str) -> None:
    """Raises LogError unless path exists and starts like an LCM log."""
    p = Path(path)
    if not p.is_file():
        raise LogError(f"{path}: no such file")
    with open(p, "rb") as f:
        head = f.read(4)
    if head != LCM_SYNC:
        raise LogError(f"{path}: not an LCM log (no LCM event sync word at its start)")


def events(path: str, channels=None):
    """Yields (channel, utime, data) of a log's events, optionally only some channels."""
    import lcm
    check_lcm_log(path)
    log = lcm.EventLog(path, "r")
    for ev in log:
        if channels is None or ev.channel in channels:
            yield ev.channel, ev.timestamp, ev.data


@dataclass
class SchemeRuns:
    """Every episode of one (problem, scheme) found in the logs, as run x episode arrays."""
    problem: str
    scheme: str
    paper_index: np.ndarray       # runs x episodes
    global_return: np.ndarray     # runs x episodes (joint-goal return)
    goal: np.ndarray              # runs x episodes (bool)
    steps: np.ndarray             # runs x episodes
    gave_up: np.ndarray           # runs x episodes (bool)
    runs_info: list = field(default_factory=list)  # drl.run_t of finished runs, by run

    @property
    def nruns(self) -> int:
        return self.paper_index.shape[0]

    @property
    def nepisodes(self) -> int:
        return self.paper_index.shape[1]

    def params(self) -> dict:
        if not self.runs_info:
            return {}
        r = self.runs_info[0]
        return dict(zip(r.param_names, r.param_values))


def load(paths) -> dict:
    """Reads logs and groups their episodes by (problem, scheme).

    Runs are kept only if they have every episode (a run that was killed half-way is left
    out, and said so on stderr). Raises LogError for a missing file, a file that is not an LCM
    log, or logs with no episodes at all."""
    drl = import_types()
    per = {}   # (problem, scheme) -> {run: {episode: msg}}
    infos = {}
    for path in paths:
        for ch, _, data in events(path, {"DRL_EPISODE", "DRL_RUN"}):
            try:
                if ch == "DRL_EPISODE":
                    m = drl.episode_t.decode(data)
                    per.setdefault((m.problem, m.scheme), {}).setdefault(m.run, {})[m.episode] = m
                else:
                    r = drl.run_t.decode(data)
                    infos.setdefault((r.problem, r.scheme), {})[r.run] = r
            except ValueError as ex:
                raise LogError(f"{path}: a {ch} message does not decode ({ex})") from ex
    if not per:
        raise LogError(f"{', '.join(map(str, paths))}: holds no drl_episode_t messages "
                       "(channel DRL_EPISODE)")
    out = {}
    for key, runs in sorted(per.items()):
        nep = max(len(eps) for eps in runs.values())
        full = sorted(r for r, eps in runs.items() if len(eps) == nep)
        if len(full) < len(runs):
            print(f"drl_plot: {key[0]} {key[1]}: {len(runs) - len(full)} incomplete run(s) "
                  "left out", file=sys.stderr)

        def arr(attr, dtype=float):
            return np.array([[getattr(runs[r][e], attr) for e in range(nep)] for r in full],
                            dtype=dtype)

        info = infos.get(key, {})
        out[key] = SchemeRuns(
            problem=key[0], scheme=key[1],
            paper_index=arr("paper_index"), global_return=arr("global_return"),
            goal=arr("goal", bool), steps=arr("steps", int), gave_up=arr("gave_up", bool),
            runs_info=[info[r] for r in full if r in info])
    return out


def first_at_or_above(curve: np.ndarray, level: float, nth: int = 1):
    """1-based episode at which curve is >= level for the nth time, or None."""
    hits = np.flatnonzero(curve >= level)
    return int(hits[nth - 1]) + 1 if len(hits) >= nth else None


@dataclass
class EvalResult:
    """Greedy evaluation episodes (drl-eval, channel DRL_EVAL) of one scheme's policy."""
    problem: str
    scheme: str
    policy: int            # index among drl-eval's inputs; -1 for the random baseline
    goal: np.ndarray       # per episode (bool)
    steps: np.ndarray

    @property
    def percent(self) -> float:
        return 100.0 * self.goal.mean()

    @property
    def stderr(self) -> float:
        p = self.goal.mean()
        return 100.0 * float(np.sqrt(p * (1 - p) / len(self.goal)))


def load_eval(paths) -> list:
    """Reads drl-eval logs: one EvalResult per (problem, scheme, policy) found."""
    drl = import_types()
    groups = {}
    for path in paths:
        for _, _, data in events(path, {"DRL_EVAL"}):
            m = drl.episode_t.decode(data)
            groups.setdefault((m.problem, m.scheme, m.run), []).append(m)
    if not groups:
        raise LogError(f"{', '.join(map(str, paths))}: holds no evaluation episodes "
                       "(channel DRL_EVAL)")
    out = []
    for (prob, scheme, pol), eps in sorted(groups.items()):
        eps.sort(key=lambda m: m.episode)
        out.append(EvalResult(prob, scheme, pol, np.array([m.goal for m in eps], bool),
                              np.array([m.steps for m in eps], int)))
    return out


def load_trajectories(path, max_episodes=None):
    """Per-step poses of drl-eval's episodes: {episode: dict of arrays}."""
    drl = import_types()
    eps = {}
    for _, _, data in events(path, {"DRL_EVAL_STEP"}):
        m = drl.eval_step_t.decode(data)
        if max_episodes is not None and m.episode >= max_episodes:
            continue
        eps.setdefault(m.episode, []).append(m)
    out = {}
    for e, steps in sorted(eps.items()):
        steps.sort(key=lambda m: m.step)
        out[e] = dict(
            scheme=steps[0].scheme,
            robot=np.array([m.robot for m in steps]),
            ball=np.array([m.ball for m in steps]),
            goal=any(m.goal for m in steps),
            terminal=steps[-1].terminal)
    if not out:
        raise LogError(f"{path}: holds no evaluation steps (channel DRL_EVAL_STEP)")
    return out


# ---------------------------------------------------------------- the command line
# One function per subcommand (cmd_NAME), registered in main(); each returns the exit status.

def message_types() -> dict:
    """{packed fingerprint (the first 8 bytes of every message): (name, class)} of every
    generated drl type."""
    drl = import_types()
    out = {}
    for name in dir(drl):
        cls = getattr(drl, name)
        fp = getattr(cls, "_get_packed_fingerprint", None)
        if callable(fp):
            out[fp()] = (f"drl.{name}", cls)
    return out


def _stamp(us: int) -> str:
    import datetime
    return datetime.datetime.fromtimestamp(us / 1e6, datetime.timezone.utc).strftime(
        "%Y-%m-%d %H:%M:%S UTC")


def summarise(path: str) -> str:
    """A text summary of one log: channels (type, count), time span, runs, evaluations."""
    types = message_types()
    channels = {}  # channel -> [type name, count]
    first = last = None
    runs = {}      # (problem, scheme, preset) -> [run_t]
    episodes = {}  # (problem, scheme) -> {run: count}
    evals = {}     # (problem, scheme, policy) -> [episodes, goals]
    for ch, utime, data in events(path):
        first = utime if first is None else min(first, utime)
        last = utime if last is None else max(last, utime)
        name, cls = types.get(data[:8], ("unknown type", None))
        c = channels.setdefault(ch, [name, 0])
        c[1] += 1
        if cls is None:
            continue
        try:
            m = cls.decode(data)
        except ValueError as ex:
            raise LogError(f"{path}: a {ch} message does not decode ({ex})") from ex
        if ch == "DRL_RUN":
            runs.setdefault((m.problem, m.scheme, m.preset), []).append(m)
        elif ch == "DRL_EPISODE":
            e = episodes.setdefault((m.problem, m.scheme), {})
            e[m.run] = e.get(m.run, 0) + 1
        elif ch == "DRL_EVAL":
            v = evals.setdefault((m.problem, m.scheme, m.run), [0, 0])
            v[0] += 1
            v[1] += m.goal != 0
    size = Path(path).stat().st_size
    lines = [f"{path}: {size / 1e6:.2f} MB, {sum(c[1] for c in channels.values())} messages"]
    if first is not None:
        lines.append(f"  time span: {_stamp(first)} .. {_stamp(last)} ({(last - first) / 1e6:.1f} s)")
    width = max([len(ch) for ch in channels] + [7])
    lines.append(f"  {'channel':<{width}}  {'type':<20} {'messages':>9}")
    for ch, (name, n) in sorted(channels.items()):
        lines.append(f"  {ch:<{width}}  {name:<20} {n:>9}")
    for (problem, scheme), per_run in sorted(episodes.items()):
        recs = sorted((r for (p, s, _), rs in runs.items() if (p, s) == (problem, scheme)
                       for r in rs), key=lambda r: r.run)
        planned = recs[0].runs if recs else None
        nep = recs[0].episodes if recs else max(per_run.values())
        full = sum(1 for n in per_run.values() if n >= nep)
        lines.append(f"  training {problem} {scheme}: {len(recs)} finished run(s)"
                     + (f" of {planned}" if planned else "")
                     + f", {nep} episodes each; {sum(per_run.values())} episode records"
                     + (f", {len(per_run) - full} incomplete run(s)" if full < len(per_run) else ""))
        configs = {}
        for r in recs:
            key = (r.preset, tuple(zip(r.param_names, r.param_values)), tuple(r.cores),
                   tuple(r.nactions))
            configs.setdefault(key, []).append(r)
        for (preset, params, cores, nact), rs in configs.items():
            lines.append(f"    configuration (runs {_ranges([r.run for r in rs])}): preset {preset}, "
                         f"RBF cores {'x'.join(map(str, cores))}, actions per agent "
                         f"{'/'.join(map(str, nact))}, Q cells {rs[0].q_cells}")
            lines.append("      " + ", ".join(f"{k} {v:g}" for k, v in params))
            fp = [r.final_performance for r in rs]
            lines.append(f"      final performance per run: mean {sum(fp) / len(fp):.2f}, "
                         f"min {min(fp):.2f}, max {max(fp):.2f}; wall "
                         f"{sum(r.wall_s for r in rs):.1f} s summed over runs")
    for (problem, scheme, pol), (n, goals) in sorted(evals.items()):
        who = "random policy" if pol < 0 else f"policy {pol}"
        lines.append(f"  evaluation {problem} {scheme} {who}: {n} episodes, "
                     f"{100.0 * goals / n:.2f} % goals")
    return "\n".join(lines)


def _ranges(xs) -> str:
    xs = sorted(xs)
    out, i = [], 0
    while i < len(xs):
        j = i
        while j + 1 < len(xs) and xs[j + 1] == xs[j] + 1:
            j += 1
        out.append(str(xs[i]) if i == j else f"{xs[i]}-{xs[j]}")
        i = j + 1
    return ",".join(out)


def cmd_summary(args) -> int:
    try:
        texts = [summarise(p) for p in args.logs]
    except LogError as ex:
        print(f"drl_logs: {ex}", file=sys.stderr)
        return 1
    print("\n\n".join(texts))
    return 0


def main(argv=None) -> int:
    import argparse
    import signal
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `drl_logs.py summary LOG | head` ends quietly
    ap = argparse.ArgumentParser(prog="drl_logs.py",
                                 description="What the project's LCM logs hold.")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND", required=True)
    p = sub.add_parser("summary", help="channels, counts, time span, runs, configurations",
                       description="Per log: every channel with its message type and count, "
                       "the time span of the stamps, the training runs of each scheme with "
                       "their configurations, and the evaluations.")
    p.add_argument("logs", nargs="+", metavar="LOG", help="LCM log files")
    p.set_defaults(func=cmd_summary)
    args = ap.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
