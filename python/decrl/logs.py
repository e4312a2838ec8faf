"""decrl.logs: reading the project's LCM logs, as a library and as the command drl-logs.

As a library: drl-train's and drl-eval's logs into numpy arrays (``load``, ``load_eval``,
``load_trajectories``). As a command:

    drl-logs summary LOG [LOG ...]         channels, message counts, time span, training runs,
                                         their configurations, evaluations
    drl-logs export LOG_OR_EXPERIMENT...    --csv OUT.csv | --parquet OUT.parquet
                                         tidy tables: one row per episode, one per run

The message classes (package ``drl``) are made by lcm-gen from lcmtypes/*.lcm when the
package is built and installed with it, as is ``decrl.constants`` (the channel names and the
field's size).
"""
from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from decrl.stats import final_window, first_at_or_above
from decrl import cli as drl_cli

LCM_SYNC = b"\xed\xa1\xda\x01"  # every LCM log event starts with this sync word


class LogError(Exception):
    """A log that cannot be used, with a message naming the file and the problem."""


def import_types():
    """The generated ``drl`` package of message classes."""
    import drl
    return drl


def constants():
    """decrl.constants: the channel names of lcmtypes/drl_channels.h and the field size of
    sim/field.h, generated when the package is built."""
    from decrl import constants as c
    return c


def check_lcm_log(path: str) -> None:
    """Raises LogError unless path exists and starts like an LCM log."""
    p = Path(path)
    if not p.is_file():
        raise LogError(f"{path}: " + ("a folder, not an LCM log" if p.is_dir() else
                                      "no such file" if not p.exists() else
                                      "not a regular file (an LCM log is one)"))
    with open(p, "rb") as f:
        head = f.read(4)
    if head != LCM_SYNC:
        raise LogError(f"{path}: not an LCM log (no LCM event sync word at its start)")


EVENT_HEADER = 4 + 8 + 8 + 4 + 4  # sync word, event number, time, channel and data lengths


def events(path: str, channels=None):
    """Yields (channel, utime, data) of a log's events, optionally only some channels.

    Every byte of the file is accounted for: LCM's reader skips damaged bytes until the next
    sync word and stops at a cut event without a word, so once the log is read through, the
    stretches it skipped and a tail that is not a whole event (a log cut by a kill or a full
    disk) are reported on stderr (damage_report), and the whole events are used."""
    import lcm
    check_lcm_log(path)
    log = lcm.EventLog(str(path), "r")
    size, pos, n, skipped = log.size(), 0, 0, []
    try:
        while True:
            ev = log.read_next_event()
            if ev is None:
                break
            end = log.tell()
            whole = EVENT_HEADER + len(ev.channel.encode()) + len(ev.data)
            if end - pos != whole:
                skipped.append((pos, end - pos - whole))
            pos, n = end, n + 1
            if channels is None or ev.channel in channels:
                yield ev.channel, ev.timestamp, ev.data
    finally:
        log.close()
    msg = damage_report(path, n, skipped, size - pos, pos)
    if msg:
        print(f"{Path(sys.argv[0]).name}: warning: {msg}", file=sys.stderr)


def damage_report(path, whole, skipped, tail, tail_at):
    """The sentence that says what of a log could not be read, or '' if all of it could."""
    parts = []
    if skipped:
        parts.append(f"{sum(b for _, b in skipped)} damaged byte(s) in {len(skipped)} "
                     f"place(s) skipped, the first before offset {skipped[0][0] + skipped[0][1]}")
    if tail > 0:
        parts.append(f"its last {tail} byte(s), from offset {tail_at}, could not be read as "
                     "events (the log is cut there or damaged)")
    if not parts:
        return ""
    return f"{path}: " + "; ".join(parts) + f"; the {whole} whole event(s) are used"


# What a run record says about its configuration, beside the named parameters: used to
# label groups of runs by what differs between them.
RUN_FIELDS = ("preset", "episodes")


@dataclass
class SchemeRuns:
    """Every run of one configuration (problem, scheme, configuration hash) found in the logs,
    as run x episode arrays. Runs are keyed by (seed, run): the same configuration trained
    with several seeds pools here, while another configuration is another SchemeRuns."""
    problem: str
    scheme: str
    paper_index: np.ndarray       # runs x episodes
    global_return: np.ndarray     # runs x episodes (joint-goal return)
    goal: np.ndarray              # runs x episodes (bool)
    steps: np.ndarray             # runs x episodes
    gave_up: np.ndarray           # runs x episodes (bool)
    runs_info: list = field(default_factory=list)  # drl.run_t of the runs, row by row
    config_hash: str = ""
    agent_return: np.ndarray = None  # runs x episodes x agents
    explore: np.ndarray = None       # runs x episodes
    seeds: list = field(default_factory=list)  # base seed of each row
    run_index: list = field(default_factory=list)  # run index of each row
    differs: dict = field(default_factory=dict)  # what sets this group apart from its siblings

    @property
    def nruns(self) -> int:
        return self.paper_index.shape[0]

    @property
    def nepisodes(self) -> int:
        return self.paper_index.shape[1]

    @property
    def experiments(self) -> list:
        return sorted({r.experiment for r in self.runs_info})

    def params(self) -> dict:
        if not self.runs_info:
            return {}
        r = self.runs_info[0]
        return dict(zip(r.param_names, r.param_values))

    def config(self) -> dict:
        """Named parameters plus preset and episodes: what labels and export columns use."""
        c = {"preset": self.runs_info[0].preset if self.runs_info else "",
             "episodes": self.nepisodes}
        c.update(self.params())
        return c

    def suffix(self) -> str:
        """'alpha 0.1, lambda 0.9' when sibling groups of the same scheme differ, else ''; a
        parameter that is a choice is named by its word ('reward shared', 'features
        compact'), and one a group does not have by its default ('reward own')."""
        return ", ".join(_setting(k, v) for k, v in self.differs.items())


# The named parameters of drl_run_t that code a choice (host/train/train_log.c): their words,
# and the word of a run that does not carry the parameter (the default).
CHOICE_WORDS = {
    "reward": ({1: "shared", 2: "shaped"}, "own"),
    "features": ({0: "gauss", 1: "compact", 2: "tiles"}, "gauss"),
}


def _setting(name, value):
    words, default = CHOICE_WORDS.get(name, (None, None))
    if words is not None:
        word = default if value is None else words.get(int(value), f"{value:g}")
        return f"{name} {word}"
    if value is None:
        return f"{name} -"
    return f"{name} {value:g}" if isinstance(value, float) else f"{name} {value}"


class Groups(dict):
    """load()'s result: SchemeRuns keyed by (problem, scheme, configuration hash). A key
    (problem, scheme) also works when exactly one configuration of that scheme is present."""

    def _one(self, key):
        hits = [k for k in self.keys() if k[:2] == tuple(key)]
        if len(hits) != 1:
            raise KeyError(key if not hits else
                           f"{key}: {len(hits)} configurations; index by (problem, scheme, hash)")
        return hits[0]

    def __getitem__(self, key):
        if len(key) == 2:
            key = self._one(key)
        return dict.__getitem__(self, key)

    def __contains__(self, key):
        if len(key) == 2:
            return sum(k[:2] == tuple(key) for k in self.keys()) == 1
        return dict.__contains__(self, key)


def manifest_of(path):
    """The manifest (dict) of an experiment folder or manifest file, or None for a bare log."""
    p = Path(path)
    m = p / "manifest.json" if p.is_dir() else (p if p.suffix == ".json" else None)
    if m is None:
        beside = p.with_name(p.name[:-len(".lcmlog")] + ".manifest.json") \
            if p.name.endswith(".lcmlog") else None
        m = beside if beside is not None and beside.is_file() else None
        if m is None:
            return None
    if not m.is_file():
        raise LogError(f"{path}: no manifest.json (not a drl-train --out experiment folder)")
    try:
        man = json.loads(m.read_text())
    except (OSError, ValueError) as ex:
        raise LogError(f"{m}: not a readable manifest ({ex})") from ex
    if not isinstance(man, dict) or man.get("format") != "drl-experiment/1":
        raise LogError(f"{m}: not a drl-train manifest (no \"format\": \"drl-experiment/1\")")
    man["_dir"] = str(m.parent)
    return man


def log_paths(inputs):
    """LCM logs of inputs, each an LCM log, an experiment folder or a manifest file."""
    out = []
    for x in inputs:
        p = Path(x)
        if p.is_dir() or p.suffix == ".json":
            man = manifest_of(p)
            out.append(str(Path(man["_dir"]) / man["log"]))
        else:
            out.append(str(p))
    return out


def _label_differences(groups):
    """Fills SchemeRuns.differs for groups of one (problem, scheme) that differ."""
    by = {}
    for g in groups:
        by.setdefault((g.problem, g.scheme), []).append(g)
    for sib in by.values():
        if len(sib) < 2:
            continue
        cfgs = [g.config() for g in sib]
        keys = sorted({k for c in cfgs for k in c})
        diff = [k for k in keys if len({repr(c.get(k)) for c in cfgs}) > 1]
        for g, c in zip(sib, cfgs):
            g.differs = {k: c.get(k) for k in diff}
            if not diff:  # same named parameters: a problem option differs; name the hash
                g.differs = {"config": g.config_hash[:8]}


def load(paths) -> Groups:
    """Reads logs (or experiment folders) and groups their runs by configuration.

    A run is identified by (configuration hash, base seed, run index): the same configuration
    with several seeds pools into one group; another configuration is another group, and
    groups of one scheme are labelled by what differs (SchemeRuns.differs). The same run
    found twice (the same log given twice) counts once. Runs are kept only if they finished
    (their drl_run_t is there and they have every episode); runs left out are said so on
    stderr. Raises LogError for a missing file, a file that is not an LCM log, or logs with
    no episodes at all."""
    drl, C = import_types(), constants()
    per = {}   # (problem, scheme, hash) -> {(seed, run): (run_t, {episode: msg})}
    seen_any = False
    for path in log_paths(paths):
        eps, infos = {}, {}
        for ch, _, data in events(path, {C.DRL_CHANNEL_EPISODE, C.DRL_CHANNEL_RUN}):
            try:
                if ch == C.DRL_CHANNEL_EPISODE:
                    m = drl.episode_t.decode(data)
                    eps.setdefault((m.problem, m.scheme, m.run), {})[m.episode] = m
                else:
                    r = drl.run_t.decode(data)
                    infos[(r.problem, r.scheme, r.run)] = r
            except ValueError as ex:
                raise LogError(f"{path}: a {ch} message does not decode ({ex}); written by "
                               "another version of drl-train?") from ex
        seen_any = seen_any or bool(eps)
        unfinished = len(set(eps) - set(infos))
        if unfinished:
            print(f"drl-logs: {path}: {unfinished} run(s) without a run record (unfinished) "
                  "left out", file=sys.stderr)
        for (prob, scheme, run), r in infos.items():
            e = eps.get((prob, scheme, run), {})
            key = (prob, scheme, r.config_hash)
            rk = (r.base_seed, run)
            g = per.setdefault(key, {})
            if rk in g:
                print(f"drl-logs: {prob} {scheme} configuration {r.config_hash[:8]} seed "
                      f"{r.base_seed} run {run} appears twice ({path}); counted once",
                      file=sys.stderr)
                continue
            g[rk] = (r, e)
    if not seen_any:
        raise LogError(f"{', '.join(map(str, paths))}: holds no drl_episode_t messages "
                       "(channel DRL_EPISODE)")
    out = Groups()
    for key, runs in sorted(per.items()):
        nep = max(r.episodes for r, _ in runs.values())
        full = sorted(k for k, (r, e) in runs.items() if len(e) == nep)
        if len(full) < len(runs):
            print(f"drl-logs: {key[0]} {key[1]}: {len(runs) - len(full)} incomplete run(s) "
                  "left out", file=sys.stderr)
        if not full:
            continue

        def arr(attr, dtype=float):
            return np.array([[getattr(runs[k][1][e], attr) for e in range(nep)] for k in full],
                            dtype=dtype)

        out[key] = SchemeRuns(
            problem=key[0], scheme=key[1],
            paper_index=arr("paper_index"), global_return=arr("global_return"),
            goal=arr("goal", bool), steps=arr("steps", int), gave_up=arr("gave_up", bool),
            runs_info=[runs[k][0] for k in full], config_hash=key[2],
            agent_return=np.array([[list(runs[k][1][e].agent_return) for e in range(nep)]
                                   for k in full], float),
            explore=arr("explore"), seeds=[k[0] for k in full], run_index=[k[1] for k in full])
    _label_differences(out.values())
    return out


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
    drl, C = import_types(), constants()
    groups = {}
    for path in paths:
        for _, _, data in events(path, {C.DRL_CHANNEL_EVAL}):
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
    drl, C = import_types(), constants()
    eps = {}
    for _, _, data in events(path, {C.DRL_CHANNEL_EVAL_STEP}):
        m = drl.eval_step_t.decode(data)
        if max_episodes is not None and m.episode >= max_episodes:
            continue
        eps.setdefault(m.episode, []).append(m)
    out = {}
    for e, steps in sorted(eps.items()):
        steps.sort(key=lambda m: m.step)
        out[e] = dict(
            problem=steps[0].problem, scheme=steps[0].scheme,
            robot=np.array([m.robot for m in steps]),
            ball=np.array([m.ball for m in steps]),
            goal=any(m.goal for m in steps),
            terminal=steps[-1].terminal)
    if not out:
        raise LogError(f"{path}: holds no evaluation steps (channel DRL_EVAL_STEP)")
    return out


# ---------------------------------------------------------------- tidy tables and summaries

def _threshold(g):
    return g.params().get("threshold")


def config_columns(groups):
    """Configuration columns shared by the tidy tables: preset, episodes, then the named
    parameters in the order drl-train writes them."""
    cols = []
    for g in groups:
        for k in g.config():
            if k not in cols:
                cols.append(k)
    return cols


def episode_rows(groups):
    """One dict per episode of every run of every group (the tidy episode table)."""
    cols = config_columns(groups)
    nag = max((g.agent_return.shape[2] for g in groups), default=0)
    for g in groups:
        cfg = g.config()
        for i, info in enumerate(g.runs_info):
            base = dict(experiment=info.experiment, config_hash=g.config_hash,
                        problem=g.problem, scheme=g.scheme)
            base.update({c: cfg.get(c, "") for c in cols})
            base.update(seed=g.seeds[i], run=g.run_index[i])
            for e in range(g.nepisodes):
                row = dict(base)
                row.update(episode=e + 1, steps=int(g.steps[i, e]),
                           paper_index=float(g.paper_index[i, e]),
                           joint_return=float(g.global_return[i, e]))
                for a in range(nag):
                    row[f"agent{a}_return"] = (float(g.agent_return[i, e, a])
                                               if a < g.agent_return.shape[2] else "")
                row.update(goal=int(g.goal[i, e]), explore=float(g.explore[i, e]),
                           gave_up=int(g.gave_up[i, e]))
                yield row


def run_rows(groups):
    """One dict per run (the tidy run table): final performance by both measures, the run's
    own time to threshold, goals, steps and wall time."""
    cols = config_columns(groups)
    for g in groups:
        cfg, thr = g.config(), _threshold(g)
        w = final_window(g.nepisodes)
        for i, info in enumerate(g.runs_info):
            row = dict(experiment=info.experiment, config_hash=g.config_hash,
                       problem=g.problem, scheme=g.scheme)
            row.update({c: cfg.get(c, "") for c in cols})
            t = first_at_or_above(g.paper_index[i], thr) if thr is not None else None
            row.update(seed=g.seeds[i], run=g.run_index[i], run_seed=info.seed % 2**64,
                       episodes=g.nepisodes,
                       final_index=float(g.paper_index[i, -w:].mean()),
                       final_joint=float(g.global_return[i, -w:].mean()),
                       ttt_index=t if t is not None else "",
                       goals=int(g.goal[i].sum()), env_steps=int(info.env_steps),
                       wall_s=float(info.wall_s), q_cells=int(info.q_cells))
            yield row


def frame(inputs, per="episode"):
    """Logs or experiment folders (one path or a list) as one pandas DataFrame of the tidy
    rows `drl-logs export` writes: per="episode" (a row per episode of every run) or per="run"
    (a row per run: final performance, time to threshold, goals, steps, wall time). A cell the
    CSV leaves empty (a threshold not reached, an agent a scheme does not have) is NA. For the
    same data as NumPy arrays (runs x episodes per configuration), use load()."""
    import pandas as pd
    if per not in ("episode", "run"):
        raise ValueError(f"per={per!r}: wants 'episode' or 'run'")
    paths = [inputs] if isinstance(inputs, (str, Path)) else list(inputs)
    groups = list(load([str(x) for x in paths]).values())
    rows = episode_rows(groups) if per == "episode" else run_rows(groups)
    df = pd.DataFrame.from_records(
        [{k: (pd.NA if v == "" else v) for k, v in r.items()} for r in rows])
    return df.convert_dtypes() if len(df) else df


def summarise_group(g) -> dict:
    """The numbers a table reports for one group, as plain JSON-ready values. +- is one
    standard error of the mean over runs."""
    w = final_window(g.nepisodes)
    fin = g.paper_index[:, -w:].mean(axis=1)
    jfin = g.global_return[:, -w:].mean(axis=1)
    thr = _threshold(g)
    curve, joint = g.paper_index.mean(axis=0), g.global_return.mean(axis=0)

    def se(x):
        return float(x.std(ddof=1) / np.sqrt(len(x))) if len(x) > 1 else None

    return dict(
        problem=g.problem, scheme=g.scheme, config_hash=g.config_hash, label_suffix=g.suffix(),
        config=g.config(), seeds=sorted(set(int(s) for s in g.seeds)),
        experiments=g.experiments, runs=g.nruns, episodes=g.nepisodes, final_window=w,
        final_index=float(fin.mean()), final_index_se=se(fin),
        final_index_median=float(np.median(fin)),
        final_joint=float(jfin.mean()), final_joint_se=se(jfin),
        threshold=thr,
        ttt_index=first_at_or_above(curve, thr) if thr is not None else None,
        ttt_joint=first_at_or_above(joint, thr) if thr is not None else None,
        goals_last_episode=float(g.goal[:, -1].mean()),
        env_steps=int(sum(r.env_steps for r in g.runs_info)),
        wall_s=float(sum(r.wall_s for r in g.runs_info)),
        q_cells=int(g.runs_info[0].q_cells) if g.runs_info else None,
        error_convention="+- one standard error of the mean over runs")


def write_csv(path, rows):
    import csv
    rows = iter(rows)
    first = next(rows, None)
    drl_cli.output_file("drl-logs", "export", path)
    n = 0
    with drl_cli.atomic(path, "w", newline="") as f:
        if first is None:
            return 0
        w = csv.DictWriter(f, fieldnames=list(first))
        w.writeheader()
        w.writerow(first)
        n = 1
        for r in rows:
            w.writerow(r)
            n += 1
    return n


def write_parquet(path, rows):
    """The same table as write_csv, as Parquet (pyarrow): typed columns, a cell the CSV leaves
    empty (a threshold not reached, an agent a scheme does not have) is null."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    rows = [{k: (None if v == "" else v) for k, v in r.items()} for r in rows]
    drl_cli.output_file("drl-logs", "export", path)
    cols = list(rows[0]) if rows else []

    def column(values):
        # 64-bit seeds do not fit Arrow's default int64
        big = any(isinstance(v, int) and v > 2**63 - 1 for v in values)
        return pa.array(values, type=pa.uint64() if big else None)

    table = pa.table({c: column([r.get(c) for r in rows]) for c in cols})
    with drl_cli.atomic(path, "wb") as f:
        pq.write_table(table, f)
    return len(rows)


def cmd_export(args) -> int:
    try:
        groups = list(load(args.inputs).values())
    except LogError as ex:
        print(f"drl-logs: {ex}", file=sys.stderr)
        return 1
    out, ext = (args.csv, ".csv") if args.csv else (args.parquet, ".parquet")
    write = write_csv if args.csv else write_parquet
    runs_out = args.runs_out or str(Path(out).with_name(Path(out).stem + "-runs" + ext))
    drl_cli.refuse_inputs_as_outputs({"--csv" if args.csv else "--parquet": out,
                                      "--runs-out": runs_out}, args.inputs)
    try:
        ne = write(out, episode_rows(groups))
        nr = write(runs_out, run_rows(groups))
    except OSError as ex:
        where = f"{ex.filename}: " if ex.filename else ""
        print(f"drl-logs: {where}{ex.strerror or ex}", file=sys.stderr)
        return 1
    print(f"drl-logs: {ne} episode rows -> {out}, {nr} run rows -> {runs_out}")
    return 0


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
    types, C = message_types(), constants()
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
        if ch == C.DRL_CHANNEL_RUN:
            runs.setdefault((m.problem, m.scheme, m.preset), []).append(m)
        elif ch == C.DRL_CHANNEL_EPISODE:
            e = episodes.setdefault((m.problem, m.scheme), {})
            e[m.run] = e.get(m.run, 0) + 1
        elif ch == C.DRL_CHANNEL_EVAL:
            v = evals.setdefault((m.problem, m.scheme, m.run), [0, 0])
            v[0] += 1
            v[1] += m.goal != 0
    if first is None:  # the sync word and then nothing whole: nothing to summarise
        raise LogError(f"{path}: holds no whole event (cut or damaged before its first one)")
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
        print(f"drl-logs: {ex}", file=sys.stderr)
        return 1
    print("\n\n".join(texts))
    return 0


@drl_cli.command("drl-logs")
def main(argv=None) -> int:
    import argparse
    import signal
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `drl-logs summary LOG | head` ends quietly
    ap = argparse.ArgumentParser(prog="drl-logs",
                                 description="What the project's LCM logs hold.")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND", required=True)
    p = sub.add_parser("summary", help="channels, counts, time span, runs, configurations",
                       description="Per log: every channel with its message type and count, "
                       "the time span of the stamps, the training runs of each scheme with "
                       "their configurations, and the evaluations.")
    p.add_argument("logs", nargs="+", metavar="LOG", help="LCM log files")
    p.set_defaults(func=cmd_summary)
    ex = sub.add_parser("export", help="tidy CSV or Parquet: one row per episode and one per run",
                        description="Tidy tables of training logs or experiment folders "
                                    "(runs keyed by configuration hash, seed, run), as CSV or "
                                    "Parquet: one row per episode (OUT) and one row per run "
                                    "(OUT's name with -runs, or --runs-out). In Parquet a cell "
                                    "the CSV leaves empty is null.")
    ex.add_argument("inputs", nargs="+", metavar="LOG_OR_EXPERIMENT")
    fmt = ex.add_mutually_exclusive_group(required=True)
    fmt.add_argument("--csv", metavar="OUT.csv")
    fmt.add_argument("--parquet", metavar="OUT.parquet")
    ex.add_argument("--runs-out", "--runs-csv", dest="runs_out", metavar="RUNS",
                    help="the run table's file (default: OUT's name with -runs)")
    ex.set_defaults(func=cmd_export)
    args = ap.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
