"""Reading drl-train's LCM logs into numpy arrays.

The generated Python message classes (package ``drl``) live in the build tree
(``build/lcmtypes/python``, made by lcm-gen at build time); ``import_types`` finds them
through $DRL_BUILD or the ``build/`` folder beside this repository's tools/.
"""
from __future__ import annotations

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
