"""drl-sweep: parameter sweeps and the authors' hill-climbing search over drl-train, on this
machine's cores or as Slurm job arrays.

    drl-sweep run SPEC.toml [--backend local|slurm] --out DIR
    drl-sweep hillclimb SPEC.toml [--backend local|slurm] --out DIR
    drl-sweep optimize SPEC.toml [--backend local|slurm] --out DIR
    drl-sweep final SPEC.toml --out DIR [--top 3] [--final-seeds 1001 1002 1003 1004]
                    [--validation-seeds 2001 2002 2003 2004]

Every evaluation is one drl-train experiment folder (DIR/experiments/...), so a sweep that is
killed and rerun with the same --out finishes without recomputing what finished; failed points
are reported, and retried with --retry-failed. Both backends run the same drl-train commands
and gather with the same code, so they give the same results. See tools/README.md for the spec.
"""
from __future__ import annotations

import argparse
import csv
import itertools
import json
import math
import os
import re
import shlex
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
import threading
from concurrent.futures import ThreadPoolExecutor, wait
from pathlib import Path

from decrl import cli as drl_cli
from decrl import logs as drl_logs

# drl-train options a spec does not sweep or fix: the spec's main table sets the first
# (SPEC_KEYS), drl-sweep itself the others (how each experiment runs, not what it learns)
SPEC_KEYS = {"runs", "episodes", "seed", "problem", "scheme", "preset"}
RESERVED = SPEC_KEYS | {"jobs", "out", "log", "policy-dir", "quiet", "overwrite", "help",
                        "stop-after", "resume", "dry-run"}


def _reserved_why(name):
    return ("set it in the spec's main table" if name in SPEC_KEYS else
            "drl-sweep sets how each experiment runs itself")


SEED_MAX = 2**64 - 1  # drl-train's --seed range
OBJECTIVES = {  # name -> (result key, +1 maximise / -1 minimise)
    "final_index": ("final_index", 1), "final_joint": ("final_joint", 1),
    "ttt_index": ("ttt_index", -1), "ttt_joint": ("ttt_joint", -1),
    "best_policy": ("best_policy", 1),
}
EVAL_PROBLEMS = ("ballpush", "mcar3d")  # drl-eval's
BEST_POLICY = "best-policy.txt"  # drl-eval --summary in an experiment folder
BEST_POLICY_JSON = "best-policy.json"  # the JSON drl-eval writes beside it


class SpecError(Exception):
    """A spec that cannot be run; the message names the key."""


# ---------------------------------------------------------------- the spec

def bin_dir():
    return drl_cli.build_dir() / "bin"


def _want(table, key, kind, where, required=True, default=None):
    if key not in table:
        if required:
            raise SpecError(f"{where}.{key}: missing (required)")
        return default
    v = table[key]
    ok = {"int": lambda x: isinstance(x, int) and not isinstance(x, bool),
          "str": lambda x: isinstance(x, str),
          "num": lambda x: isinstance(x, (int, float)) and not isinstance(x, bool)}[kind]
    if not ok(v):
        raise SpecError(f"{where}.{key}: wants {'an integer' if kind == 'int' else 'a number' if kind == 'num' else 'a string'}, "
                        f"got {v!r}")
    return v


def _unknown(table, allowed, where):
    for k in table:
        if k not in allowed:
            raise SpecError(f"{where}.{k}: unknown key (allowed: {', '.join(sorted(allowed))})")


def _common(t, where, scheme_key):
    out = dict(problem=_want(t, "problem", "str", where),
               runs=_want(t, "runs", "int", where), episodes=_want(t, "episodes", "int", where),
               seed=_want(t, "seed", "int", where, False, 1),
               preset=_want(t, "preset", "str", where, False, "paper"))
    for k in ("runs", "episodes"):
        if out[k] < 1:
            raise SpecError(f"{where}.{k}: wants an integer >= 1, got {out[k]}")
    if not 0 <= out["seed"] <= SEED_MAX:
        raise SpecError(f"{where}.seed: wants an integer in 0..2^64-1 (drl-train's --seed)")
    seeds = t.get("seeds")
    if seeds is not None:
        if (not isinstance(seeds, list) or not seeds or
                not all(isinstance(s, int) and not isinstance(s, bool) and 0 <= s <= SEED_MAX
                        for s in seeds)):
            raise SpecError(f"{where}.seeds: wants a non-empty list of integers in 0..2^64-1 "
                            "(drl-train's --seed)")
        out["seeds"] = list(dict.fromkeys(seeds))
    else:
        out["seeds"] = [out["seed"]]
    opts = t.get("options")
    if opts is not None:
        if not isinstance(opts, dict) or not opts:
            raise SpecError(f"{where}.options: wants a table of drl-train options held fixed, "
                            "e.g. options = { features = \"tiles\" }")
        for k, v in opts.items():
            if k.startswith("-"):
                raise SpecError(f"{where}.options.{k}: names go without --")
            if k in RESERVED:
                raise SpecError(f"{where}.options.{k}: not an option to fix here "
                                f"({_reserved_why(k)})")
            if isinstance(v, bool) or not isinstance(v, (int, float, str)):
                raise SpecError(f"{where}.options.{k}: wants a number or a string, got {v!r}")
        out["options"] = dict(opts)  # only when given: older specs stay as they were
    return out


def eval_settings(t, out, where):
    """objective = "best_policy": the greedy score of the best of each evaluation's runs, by
    drl-eval --experiment after its drl-train (select_episodes a run to choose, eval_episodes
    new ones to score it: 100 and 1000, the paper's); out["eval"] holds them. The two keys
    without that objective are refused."""
    given = [k for k in ("eval_episodes", "select_episodes") if k in t]
    if out["objective"] != "best_policy":
        if given:
            raise SpecError(f"{where}.{given[0]}: only with objective = \"best_policy\"")
        return
    if out["problem"] not in EVAL_PROBLEMS:
        raise SpecError(f"{where}.objective: best_policy needs drl-eval, which knows "
                        f"{', '.join(EVAL_PROBLEMS)}, not {out['problem']}")
    ev = {}
    for k, default in (("eval_episodes", 1000), ("select_episodes", 100)):
        ev[k] = _want(t, k, "int", where, False, default)
        if not 1 <= ev[k] <= 100000000:
            raise SpecError(f"{where}.{k}: wants an integer in 1..100000000, got {ev[k]}")
    out["eval"] = ev


def option_args(spec):
    """drl-train arguments of the spec's fixed options (its `options` table)."""
    args = []
    for k, v in spec.get("options", {}).items():
        args += [f"--{k}", fmt_value(v)]
    return args


def check_options(spec, scheme, where):
    """The fixed options together, on this scheme: SpecError naming the first refused."""
    if spec.get("options"):
        check_option(spec["problem"], scheme, spec["preset"], None, None, f"{where}.options",
                     option_args(spec))


def check_together(spec, scheme, point, where):
    """The swept parameters at one point (each checked alone before) together with the fixed
    options: two that exclude each other (explore softmax and an epsilon) would otherwise make
    every evaluation fail. SpecError naming them."""
    args = list(option_args(spec))
    for k, v in point.items():
        args += [f"--{k}", fmt_value(v)]
    check_option(spec["problem"], scheme, spec["preset"], None, None,
                 f"{where} ({', '.join(f'{k} = {v!r}' for k, v in point.items())}, together)",
                 args)


def check_option(problem, scheme, preset, name, value, where, fixed=()):
    """Asks drl-train whether --name value applies to problem (a 1-step, 1-episode run), with
    the spec's fixed options (`fixed`, drl-train arguments) beside it; name None: those
    alone."""
    if name is not None and not re.fullmatch(r"[a-z][a-z0-9-]*", name):
        raise SpecError(f"{where}: '{name}' is not a drl-train option name (as in its --help, "
                        "without --: alpha, lambda, trace-cutoff)")
    if name in RESERVED:
        raise SpecError(f"{where}: '{name}' is not a parameter to sweep ({_reserved_why(name)})")
    if name is not None and f"--{name}" in fixed[::2]:
        raise SpecError(f"{where}: '{name}' is also in the spec's options table: a parameter "
                        "is either swept or held fixed")
    mine = [] if name is None else [f"--{name}", fmt_value(value)]
    with tempfile.TemporaryDirectory() as d:
        r = subprocess.run([str(bin_dir() / "drl-train"), "--problem", problem, "--scheme",
                            scheme, "--preset", preset, "--runs", "1", "--episodes", "1",
                            "--max-steps", "1", "--jobs", "1", "--quiet", "--out",
                            f"{d}/e", *fixed, *mine],
                           capture_output=True, text=True)
    if r.returncode != 0:
        lines = [l for l in r.stderr.splitlines()
                 if l.startswith("drl-train:") and "created directory" not in l]
        msg = lines[0] if lines else f"exit {r.returncode}"
        msg = msg.replace("drl-train: ", "").replace(" (see --help)", "")
        if name is None:
            raise SpecError(f"{where}: {msg}")
        if "unknown option" in msg or "does not apply to problem" in msg:
            msg = f"drl-train has no option --{name} for problem {problem}"
        raise SpecError(f"{where} = {value!r}: {msg}")


def fmt_value(v):
    if isinstance(v, float):
        return repr(round(v, 10)).rstrip("0").rstrip(".") if "e" not in repr(v) else repr(v)
    return str(v)


def read_toml(path):
    """The spec file as a dict, or SpecError saying why not (main names the file)."""
    try:
        return tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as ex:
        raise SpecError(ex.strerror) from ex
    except UnicodeDecodeError as ex:
        raise SpecError(f"not a text file (byte {ex.start} is not UTF-8); "
                        "a spec is a TOML file") from ex
    except tomllib.TOMLDecodeError as ex:
        raise SpecError(f"not valid TOML ({ex})") from ex


def load_spec(path, mode):
    spec = read_toml(path)
    if not (bin_dir() / "drl-train").exists():
        raise SpecError(f"{bin_dir() / 'drl-train'} missing: build first (make)")
    if mode == "run":
        _unknown(spec, {"sweep", "grid"}, "spec")
        if "sweep" not in spec:
            raise SpecError("sweep: missing table [sweep]")
        t = spec["sweep"]
        _unknown(t, {"problem", "schemes", "runs", "episodes", "seed", "seeds", "preset",
                     "options"}, "sweep")
        out = _common(t, "sweep", "schemes")
        sch = t.get("schemes")
        if not isinstance(sch, list) or not sch or not all(isinstance(s, str) for s in sch):
            raise SpecError("sweep.schemes: wants a non-empty list of scheme names")
        out["schemes"] = sch
        for sc in sch:  # the scheme itself (and problem, preset, fixed options) first
            check_scheme(out, sc, "sweep.schemes")
            check_options(out, sc, "sweep")
        grid = spec.get("grid")
        if not isinstance(grid, dict) or not grid:
            raise SpecError("grid: missing or empty table [grid] (give parameter lists, e.g. "
                            "alpha = [0.1, 0.2])")
        out["grid"] = {}
        for k, vals in grid.items():
            if not isinstance(vals, list):
                raise SpecError(f"grid.{k}: wants a list of values, got {vals!r}")
            if not vals:
                raise SpecError(f"grid.{k}: empty list")
            if not all(isinstance(v, (int, float, str)) and not isinstance(v, bool)
                       for v in vals):
                raise SpecError(f"grid.{k}: wants numbers or strings, got {vals!r}")
            if len(set(map(fmt_value, vals))) != len(vals):
                raise SpecError(f"grid.{k}: repeated values")
            for s in sch:
                for v in vals:
                    check_option(out["problem"], s, out["preset"], k, v, f"grid.{k}",
                                 option_args(out))
            out["grid"][k] = vals
        if len(out["grid"]) > 1:
            for sc in sch:
                check_together(out, sc, {k: v[0] for k, v in out["grid"].items()}, "grid")
        return out
    _unknown(spec, {"hillclimb", "param"}, "spec")
    if "hillclimb" not in spec:
        raise SpecError("hillclimb: missing table [hillclimb]")
    t = spec["hillclimb"]
    _unknown(t, {"problem", "scheme", "runs", "episodes", "seed", "seeds", "preset",
                 "objective", "peaks", "pairs", "options", "eval_episodes", "select_episodes"},
             "hillclimb")
    out = _common(t, "hillclimb", "scheme")
    out["scheme"] = _want(t, "scheme", "str", "hillclimb")
    out["objective"] = _want(t, "objective", "str", "hillclimb", False, "final_index")
    if out["objective"] not in OBJECTIVES:
        raise SpecError(f"hillclimb.objective: '{out['objective']}' is not one of "
                        f"{', '.join(OBJECTIVES)}")
    eval_settings(t, out, "hillclimb")
    check_scheme(out, out["scheme"], "hillclimb.scheme")
    check_options(out, out["scheme"], "hillclimb")
    # The authors' hilloptions.m `peaks`: probes at +-1 .. +-peaks steps (theirs: 2).
    out["peaks"] = _want(t, "peaks", "int", "hillclimb", False, 2)
    if out["peaks"] < 1:
        raise SpecError(f"hillclimb.peaks: wants an integer >= 1 (probes at +-1 .. +-peaks "
                        f"steps), got {out['peaks']}")
    # Not the authors': once a sweep of one-parameter probes finds nothing, probe every move of
    # two parameters at once by +-1 .. +-pairs steps each (0: off, the authors' search).
    out["pairs"] = _want(t, "pairs", "int", "hillclimb", False, 0)
    if out["pairs"] < 0:
        raise SpecError(f"hillclimb.pairs: wants an integer >= 0 (0: the authors' search; N: "
                        f"moves of two parameters by +-1 .. +-N steps each), got {out['pairs']}")
    params = spec.get("param")
    if not isinstance(params, list) or not params:
        raise SpecError("param: missing [[param]] entries (name, start, step, min, max)")
    out["params"] = []
    for i, p in enumerate(params):
        where = f"param[{i}]"
        _unknown(p, {"name", "start", "step", "min", "max"}, where)
        q = dict(name=_want(p, "name", "str", where))
        where = f"param[{i}] ({q['name']})"
        for k in ("start", "step", "min", "max"):
            q[k] = float(_want(p, k, "num", where))
        if q["step"] <= 0:
            raise SpecError(f"{where}.step: wants a positive step")
        if not q["min"] <= q["start"] <= q["max"]:
            raise SpecError(f"{where}.start: {q['start']} outside [min, max] = "
                            f"[{q['min']}, {q['max']}]")
        if any(x["name"] == q["name"] for x in out["params"]):
            raise SpecError(f"{where}.name: '{q['name']}' given twice")
        for v in (q["min"], q["max"], q["start"]):
            check_option(out["problem"], out["scheme"], out["preset"], q["name"], v,
                         f"param.{q['name']}", option_args(out))
        out["params"].append(q)
    if len(out["params"]) > 1:
        check_together(out, out["scheme"], {q["name"]: q["start"] for q in out["params"]},
                       "param")
    return out


def check_scheme(spec, scheme, where):
    with tempfile.TemporaryDirectory() as d:
        r = subprocess.run([str(bin_dir() / "drl-train"), "--problem", spec["problem"],
                            "--scheme", scheme, "--preset", spec["preset"], "--runs", "1",
                            "--episodes", "1", "--max-steps", "1", "--jobs", "1", "--quiet",
                            "--out", f"{d}/e"], capture_output=True, text=True)
    if r.returncode != 0:
        lines = [l for l in r.stderr.splitlines()
                 if l.startswith("drl-train:") and "created directory" not in l]
        msg = (lines[0] if lines else f"exit {r.returncode}").replace("drl-train: ", "")
        raise SpecError(f"{where} = {scheme!r}: {msg}")


# ---------------------------------------------------------------- evaluations (tasks)

def point_name(point):
    return "__".join(f"{k}_{fmt_value(v)}" for k, v in point.items()) or "default"


# An experiment folder in one of these states keeps its finished runs for drl-train --resume
# (stopped by --stop-after; interrupted; running: its drl-train was killed, or is still at it,
# which --resume's lock on the folder refuses).
RESUMABLE = ("stopped", "interrupted", "running")


class Task:
    """One drl-train experiment: a scheme at a point with one seed."""

    def __init__(self, out, spec, scheme, point, seed):
        self.scheme, self.point, self.seed = scheme, dict(point), seed
        self.folder = Path(out) / "experiments" / scheme / point_name(point) / f"seed{seed}"
        self.args = ["--problem", spec["problem"], "--scheme", scheme, "--preset",
                     spec["preset"], "--runs", str(spec["runs"]), "--episodes",
                     str(spec["episodes"]), "--seed", str(seed), "--quiet", *option_args(spec)]
        for k, v in point.items():
            self.args += [f"--{k}", fmt_value(v)]
        self.name = f"{scheme}/{point_name(point)}/seed{seed}"
        self.eval, self.runs, self.problem, self.preset = (spec.get("eval"), spec["runs"],
                                                           spec["problem"], spec["preset"])
        self.stop_after = None  # a number of runs: only the experiment's first runs (pruning)

    def eval_command(self):
        """drl-eval of the experiment's runs: the best by select_episodes each, scored over
        eval_episodes, into BEST_POLICY (and .json) in its folder."""
        ev = self.eval
        sel = ["--select-episodes", str(ev["select_episodes"])] if self.runs > 1 else []
        return [str(bin_dir() / "drl-eval"), "--problem", self.problem, "--preset", self.preset,
                "--episodes", str(ev["eval_episodes"]), *sel, "--quiet", "--experiment",
                str(self.folder), "--summary", str(self.folder / BEST_POLICY)]

    def command(self, jobs=1):
        train = [str(bin_dir() / "drl-train"), *self.args, "--jobs", str(jobs), "--out",
                 str(self.folder), "--overwrite"]
        status, done = self.state()
        if status in RESUMABLE and done:  # some of its runs are there: go on from them
            train = [str(bin_dir() / "drl-train"), "--resume", str(self.folder), "--jobs",
                     str(jobs), "--quiet"]
        if self.stop_after:
            return train + ["--stop-after", str(self.stop_after)]
        if not self.eval:
            return train
        # the training (unless it finished before), then its best policy's greedy score
        steps = ([] if self.trained() else [shlex.join(train)]) + [shlex.join(self.eval_command())]
        return ["bash", "-c", " && ".join(steps)]

    def evaluated(self):
        """The drl-eval of this experiment's runs is there (best_policy objective)."""
        try:
            js = json.loads((self.folder / BEST_POLICY_JSON).read_text())
        except (OSError, ValueError):
            return False
        ev = self.eval
        return (js.get("candidates") == self.runs and js.get("episodes") == ev["eval_episodes"]
                and (self.runs == 1 or js.get("select_episodes") == ev["select_episodes"]))

    def finished(self):
        if self.stop_after:
            status, done = self.state()
            return (status == "complete" or status in RESUMABLE) and done >= self.stop_after
        return self.trained() and (not self.eval or self.evaluated())

    def trained(self):
        return self.state()[0] == "complete"

    def state(self):
        """(status, runs finished) of the experiment in the folder if it is this task's
        (the same arguments, --jobs, --out and --stop-after aside: results do not depend on
        them), else (None, 0)."""
        m = self.folder / "manifest.json"
        try:
            man = json.loads(m.read_text())
        except (OSError, ValueError):
            return None, 0
        cmd = man.get("command", [])[1:]
        strip = []
        i = 0
        while i < len(cmd):
            if cmd[i] in ("--jobs", "--out", "--stop-after"):
                i += 2
                continue
            if cmd[i] != "--overwrite":
                strip.append(cmd[i])
            i += 1
        if strip != self.args:
            return None, 0
        return man.get("status"), len(man.get("run_results", []))

    def first_runs(self, k):
        """The manifest's records of the experiment's first k runs (run order)."""
        man = json.loads((self.folder / "manifest.json").read_text())
        return sorted(man["run_results"], key=lambda e: e["run"])[:k]

    @property
    def failed_mark(self):
        return self.folder.parent / f"seed{self.seed}.failed"


class Progress:
    """The state of a round of evaluations on stderr: one line rewritten in place on a
    terminal, a plain line every DRL_PROGRESS_S seconds (default 10) otherwise, and a last
    line when the round ends."""

    def __init__(self, name, total, stream=None):
        self.name, self.total, self.t0 = name, total, time.monotonic()
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.every = progress_interval()
        self.last = None
        self.done = self.running = self.failed = 0

    def line(self):
        el = time.monotonic() - self.t0
        ended = self.done + self.failed
        eta = ""
        if 0 < ended < self.total:
            eta = f", ETA {clock(el / ended * (self.total - ended))}"
        return (f"drl-sweep: {self.name}: {ended} of {self.total} evaluations done "
                f"({self.running} running, {self.failed} failed), {clock(el)} elapsed{eta}")

    def update(self, done, running, failed, force=False):
        changed = (done, running, failed) != (self.done, self.running, self.failed)
        self.done, self.running, self.failed = done, running, failed
        now = time.monotonic()
        if self.tty:
            if changed or force or self.last is None or now - self.last >= 1:
                self.stream.write("\r\033[K" + self.line())
                self.stream.flush()
                self.last = now
        elif force or self.last is None or now - self.last >= self.every:
            print(self.line(), file=self.stream, flush=True)
            self.last = now

    def close(self):
        if self.tty:
            self.stream.write("\r\033[K")
        print(self.line(), file=self.stream, flush=True)


def clock(sec):
    sec = int(round(sec))
    if sec >= 3600:
        return f"{sec // 3600}h{sec // 60 % 60:02d}m"
    return f"{sec // 60}m{sec % 60:02d}s"


def progress_interval():
    """DRL_PROGRESS_S, checked as the C programs check it (cli_progress_init): seconds in
    [0.001, 1e6]; set but empty is no number either. A value they would refuse would only
    fail every drl-train this sweep starts."""
    v = os.environ.get("DRL_PROGRESS_S")
    if v is None:
        return 10.0
    try:
        x = float(v) if v.strip() == v else float("nan")
    except ValueError:
        x = float("nan")
    if not 1e-3 <= x <= 1e6:
        raise RuntimeError(f"DRL_PROGRESS_S={v!r}: wants seconds in [0.001, 1e6], as drl-train "
                           "does (unset for the default, 10)")
    return x


class Interrupted(Exception):
    """Ctrl-C during a round: the evaluations that were running are not marked failed, so
    a rerun with the same --out runs them again."""


class Stopped(KeyboardInterrupt):
    """SIGTERM or SIGHUP (a kill, a closed terminal, a cluster's time limit): handled as a
    Ctrl-C is, so the drl-train processes are stopped with the driver instead of left
    running (and a rerun would find them still writing)."""

    seen = None  # the signal number, for the exit status


def _stop_on_signal(signum, frame):
    Stopped.seen = signum
    raise Stopped()


def _terminate_tree(pid):
    """SIGTERM to pid's descendants, then to pid: an evaluation's bash -c chain would die
    alone and leave its drl-train running. (The children stay in the driver's process group,
    so a signal to that group, a terminal's Ctrl-C or a kill of the group, reaches them all.)"""
    kids = {}
    for d in Path("/proc").glob("[0-9]*"):
        try:
            ppid = int((d / "stat").read_text().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
        kids.setdefault(ppid, []).append(int(d.name))
    order, todo = [], [pid]
    while todo:
        q = todo.pop()
        order.append(q)
        todo += kids.get(q, [])
    for q in reversed(order):  # the deepest first: drl-train before the bash waiting on it
        try:
            os.kill(q, signal.SIGTERM)
        except ProcessLookupError:
            pass


def run_local(tasks, out, jobs, progress):
    logs = Path(out) / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    lock = threading.Lock()
    state = {"running": 0, "done": 0, "failed": 0, "stop": False}
    # fewer evaluations than cores (a pruner's few survivors, a final round): each gets a
    # share of the cores for its runs (results do not depend on --jobs)
    per = max(1, jobs // max(1, len(tasks)))
    procs = set()

    def one(t):
        with lock:
            if state["stop"]:
                return None
            state["running"] += 1
        t.folder.parent.mkdir(parents=True, exist_ok=True)
        with open(logs / (t.name.replace("/", "--") + ".out"), "w") as f:
            proc = subprocess.Popen(t.command(per), stdout=f, stderr=subprocess.STDOUT)
            with lock:
                procs.add(proc)
            code = proc.wait()
            with lock:
                procs.discard(proc)
        with lock:
            state["running"] -= 1
            # stopped by us, or by the terminal's Ctrl-C that reached the whole process
            # group: neither finished nor failed
            if state["stop"] or code in (-signal.SIGINT, 128 + signal.SIGINT):
                return None
            state["done" if code == 0 else "failed"] += 1
        if code != 0:
            what = "drl-train, then drl-eval," if t.eval else "drl-train"
            t.failed_mark.write_text(f"{what} exit {code}; see {f.name}\n")
        else:
            t.failed_mark.unlink(missing_ok=True)
        return code

    ex = ThreadPoolExecutor(max_workers=max(1, jobs))
    futures = [ex.submit(one, t) for t in tasks]
    try:
        while not all(f.done() for f in futures):
            wait(futures, timeout=0.5)
            with lock:
                progress.update(state["done"], state["running"], state["failed"])
    except KeyboardInterrupt:
        with lock:
            state["stop"] = True
            for proc in procs:  # drl-train keeps its finished runs, marks the rest interrupted
                _terminate_tree(proc.pid)
        ex.shutdown(wait=True, cancel_futures=True)
        raise Interrupted() from None
    ex.shutdown(wait=True)
    progress.update(state["done"], state["running"], state["failed"])
    return [f.result() for f in futures]


def slurm_opts(args):
    o = []
    for flag, v in (("--partition", args.partition), ("--account", args.account),
                    ("--time", args.time), ("--mem", args.mem)):
        if v:
            o.append(f"{flag}={v}")
    return o


def _sh(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: {r.stderr.strip() or 'exit ' + str(r.returncode)}")
    return r.stdout.strip()


def wait_job(job, poll=0.5, tick=None):
    """Waits until no record of job (all array tasks) is pending or running; tick() is
    called on every poll."""
    while True:
        r = subprocess.run(["squeue", "-h", "-j", job, "-o", "%T"], capture_output=True,
                           text=True)
        states = r.stdout.split()
        if r.returncode != 0 or not states:
            return
        if tick:
            tick()
        time.sleep(poll)


def run_slurm(tasks, out, args, round_name):
    """One job array (a task per evaluation, %A_%a output names, a throttle), then a gather
    job that depends on it (afterok) and checks every task's experiment."""
    d = Path(out) / "slurm" / round_name
    d.mkdir(parents=True, exist_ok=True)
    for t in tasks:
        t.folder.parent.mkdir(parents=True, exist_ok=True)
    drl_cli.write_text(d / "tasks.txt", "".join(shlex.join(t.command(args.cpus)) + "\n"
                                         for t in tasks))
    drl_cli.write_text(d / "task.sh",
        "#!/bin/bash\n# One evaluation: line SLURM_ARRAY_TASK_ID + 1 of tasks.txt.\n"
        "set -euo pipefail\n"
        f'line=$(sed -n "$((SLURM_ARRAY_TASK_ID + 1))p" {shlex.quote(str(d / "tasks.txt"))})\n'
        'exec bash -c "$line"\n')
    drl_cli.write_text(d / "gather.sh",
        "#!/bin/bash\n# Runs once every task succeeded: checks each experiment's manifest.\n"
        f"exec {shlex.quote(sys.executable)} -m decrl.tools.sweep "
        f"check {shlex.quote(str(d / 'tasks.txt'))}\n")
    n = len(tasks)
    throttle = f"%{args.throttle}" if args.throttle else ""
    common = ["--parsable", "--chdir", str(Path(out).resolve()), *slurm_opts(args)]
    job = _sh(["sbatch", *common, f"--array=0-{n - 1}{throttle}", "--job-name",
               f"drl-sweep-{round_name}", f"--cpus-per-task={args.cpus}",
               "--output", str(d / "%A_%a.out"), str(d / "task.sh")]).split(";")[0]
    gather = _sh(["sbatch", *common, f"--dependency=afterok:{job}", "--kill-on-invalid-dep=yes",
                  "--job-name", f"drl-sweep-{round_name}-gather", "--output",
                  str(d / "gather_%j.out"), str(d / "gather.sh")]).split(";")[0]
    drl_cli.write_text(d / "jobs.json",
                       json.dumps({"array": job, "gather": gather, "tasks": n}) + "\n")
    print(f"drl-sweep: {round_name}: job array {job} ({n} tasks), gather job {gather}",
          file=sys.stderr)
    progress = Progress(round_name, n)
    try:
        wait_job(job, tick=lambda: progress.update(sum(t.finished() for t in tasks), 0, 0))
    except KeyboardInterrupt:
        subprocess.run(["scancel", job, gather], capture_output=True)
        raise Interrupted() from None
    progress.close()
    codes = []
    for t in tasks:
        ok = t.finished()
        codes.append(0 if ok else 1)
        if ok:
            t.failed_mark.unlink(missing_ok=True)
        else:
            t.failed_mark.write_text(f"slurm task of array {job} did not finish; see {d}\n")
    if any(codes):  # the gather job will never run (afterok): do not leave it queued
        subprocess.run(["scancel", gather], capture_output=True)
    else:
        wait_job(gather)
    return codes


def evaluate(tasks, out, args, round_name):
    """Runs the tasks that have not finished; returns the names that failed."""
    todo, failed_before = [], []
    for t in tasks:
        if t.finished():
            continue
        if t.failed_mark.exists() and not args.retry_failed:
            failed_before.append(t.name)
            continue
        todo.append(t)
    done = [t for t in tasks if t not in todo and t.name not in failed_before]
    if done:
        shown = ", ".join(t.name for t in done[:4]) + (", ..." if len(done) > 4 else "")
        # the folder the names are relative to (OUT/experiments; an optimize study's
        # OUT/trials)
        where = os.path.commonpath([str(t.folder)[:-len(t.name)] or "." for t in done])
        print(f"drl-sweep: {round_name}: reusing {len(done)} of {len(tasks)} evaluations "
              f"finished before (experiment folders under {where}: {shown}); {len(todo)} to "
              "run", file=sys.stderr)
    if failed_before:
        print(f"drl-sweep: {round_name}: {len(failed_before)} evaluation(s) failed before and "
              "are not retried (give --retry-failed): " + ", ".join(failed_before),
              file=sys.stderr)
    if todo:
        if args.backend == "slurm":
            codes = run_slurm(todo, out, args, round_name)
        else:
            progress = Progress(round_name, len(todo))
            codes = run_local(todo, out, args.jobs, progress)
            progress.close()
        if any(c is None for c in codes):
            # an evaluation's drl-train was interrupted (SIGINT reached it but not this
            # driver, e.g. a driver started in the background): stop as a Ctrl-C here does,
            # the interrupted ones neither finished nor failed
            raise Interrupted()
        newly = [t.name for t, c in zip(todo, codes) if c != 0]
        if newly:
            print(f"drl-sweep: {round_name}: {len(newly)} evaluation(s) failed: "
                  + ", ".join(newly), file=sys.stderr)
        failed_before += newly
    return failed_before


# ---------------------------------------------------------------- results

def point_result(folders, episodes):
    """Pooled results over the seeds' experiment folders of one (scheme, point)."""
    g = list(drl_logs.load(folders).values())
    if len(g) != 1:
        raise RuntimeError(f"{folders[0]}: expected one configuration, found {len(g)}")
    s = drl_logs.summarise_group(g[0])
    best = {}
    jsons = [Path(f) / BEST_POLICY_JSON for f in folders]
    if all(j.exists() for j in jsons):  # best_policy objective: mean over the seeds
        pct = [json.loads(j.read_text())["percent"] for j in jsons]
        best = dict(best_policy=round(sum(pct) / len(pct), 4),
                    best_policy_seeds=" ".join(f"{v:g}" for v in pct))
    return dict(**best, seeds=" ".join(map(str, s["seeds"])), runs=s["runs"], episodes=s["episodes"],
                final_index=round(s["final_index"], 6),
                final_index_se=round(s["final_index_se"], 6) if s["final_index_se"] is not None else "",
                final_joint=round(s["final_joint"], 6),
                final_joint_se=round(s["final_joint_se"], 6) if s["final_joint_se"] is not None else "",
                ttt_index=s["ttt_index"] if s["ttt_index"] is not None else "",
                ttt_joint=s["ttt_joint"] if s["ttt_joint"] is not None else "",
                env_steps=s["env_steps"], wall_s=round(s["wall_s"], 3))


def score(res, objective, episodes):
    key, sign = OBJECTIVES[objective]
    v = res[key]
    if v == "":  # threshold never reached: worse than reaching it at the last episode
        v = episodes + 1
    return sign * float(v)


def write_rows(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


# ---------------------------------------------------------------- run

def cmd_run(args):
    spec = load_spec(args.spec, "run")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    keys = list(spec["grid"])
    points = [dict(zip(keys, vals)) for vals in itertools.product(*spec["grid"].values())]
    tasks = [Task(out, spec, s, p, seed) for s in spec["schemes"] for p in points
             for seed in spec["seeds"]]
    drl_cli.write_text(out / "spec.json", json.dumps(spec, indent=1) + "\n")
    failed = set(evaluate(tasks, out, args, "run"))
    rows = []
    for s in spec["schemes"]:
        for p in points:
            ts = [t for t in tasks if t.scheme == s and t.point == p]
            row = dict(scheme=s, **p)
            if any(t.name in failed or not t.finished() for t in ts):
                row.update(status="failed")
            else:
                row.update(status="ok", **point_result([t.folder for t in ts],
                                                       spec["episodes"]))
            rows.append(row)
    cols = []
    for r in rows:
        cols += [k for k in r if k not in cols]
    rows = [{c: r.get(c, "") for c in cols} for r in rows]
    write_rows(out / "results.csv", rows)
    plot_sweep(out, spec, keys, rows)
    print(f"drl-sweep: {len(rows)} rows -> {out / 'results.csv'}"
          + (f"; {len(failed)} evaluation(s) failed" if failed else ""))
    return 1 if failed else 0


def plot_sweep(out, spec, keys, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ok = [r for r in rows if r["status"] == "ok"]
    if not ok:
        return
    for k in keys:  # sensitivity: final performance against one parameter, others fixed
        fig, ax = plt.subplots(figsize=(6.5, 4.2))
        others = [o for o in keys if o != k]
        for s in spec["schemes"]:
            combos = sorted({tuple(r[o] for o in others) for r in ok if r["scheme"] == s},
                            key=str)
            for c in combos:
                pts = sorted(((r[k], r["final_index"], r["final_index_se"]) for r in ok
                              if r["scheme"] == s and tuple(r[o] for o in others) == c),
                             key=lambda x: x[0])
                if not pts or not all(isinstance(x[0], (int, float)) for x in pts):
                    continue
                lab = s + ("" if not others else " (" + ", ".join(
                    f"{o} {fmt_value(v)}" for o, v in zip(others, c)) + ")")
                ax.errorbar([x[0] for x in pts], [x[1] for x in pts],
                            yerr=[x[2] or 0 for x in pts], marker="o", capsize=3, label=lab)
        ax.set_xlabel(k)
        ax.set_ylabel("final performance, paper index (+- s.e.)")
        ax.set_title(f"{spec['problem']}: sensitivity to {k}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        drl_cli.savefig(fig, out / f"sensitivity-{k}.png", dpi=200)
        drl_cli.savefig(fig, out / f"sensitivity-{k}.pdf")
        plt.close(fig)
    if len(keys) == 2:
        a, b = keys
        va, vb = spec["grid"][a], spec["grid"][b]
        fig, axes = plt.subplots(1, len(spec["schemes"]), squeeze=False,
                                 figsize=(4.6 * len(spec["schemes"]), 4))
        for ax, s in zip(axes[0], spec["schemes"]):
            z = [[next((r["final_index"] for r in ok if r["scheme"] == s and r[a] == x
                        and r[b] == y), float("nan")) for x in va] for y in vb]
            im = ax.imshow(z, origin="lower", aspect="auto", cmap="viridis")
            ax.set_xticks(range(len(va)), [fmt_value(x) for x in va])
            ax.set_yticks(range(len(vb)), [fmt_value(y) for y in vb])
            ax.set_xlabel(a)
            ax.set_ylabel(b)
            ax.set_title(s)
            for i, row in enumerate(z):
                for j, v in enumerate(row):
                    if not math.isnan(v):
                        ax.text(j, i, f"{v:.0f}", ha="center", va="center", fontsize=8,
                                bbox=dict(boxstyle="round", fc="white", alpha=0.7, lw=0))
            fig.colorbar(im, ax=ax, label="final performance (paper index)")
        fig.tight_layout()
        drl_cli.savefig(fig, out / f"heatmap-{a}-{b}.png", dpi=200)
        drl_cli.savefig(fig, out / f"heatmap-{a}-{b}.pdf")
        plt.close(fig)


# ---------------------------------------------------------------- hill climbing

class Climber:
    """The authors' search on the grid min:step:max of each parameter."""

    def __init__(self, spec, out, args):
        self.spec, self.out, self.args = spec, Path(out), args
        self.p = spec["params"]
        self.kmax = [int(math.floor((q["max"] - q["min"]) / q["step"] + 1e-9)) for q in self.p]
        self.cache = {}     # grid index tuple -> result dict
        self.order = []     # evaluation order
        self.rounds = 0

    def value(self, j, k):
        q = self.p[j]
        return round(q["min"] + k * q["step"], 10)

    def point(self, ks):
        return {q["name"]: self.value(j, k) for j, (q, k) in enumerate(zip(self.p, ks))}

    def tasks(self, point):
        return [Task(self.out, self.spec, self.spec["scheme"], point, s)
                for s in self.spec["seeds"]]

    def evaluate(self, entries):
        """entries: [(grid index tuple, point)]; evaluates those not cached as one round."""
        new = [(ks, pt) for ks, pt in entries if ks not in self.cache]
        new = list({ks: (ks, pt) for ks, pt in new}.values())
        if not new:
            return
        self.rounds += 1
        tasks = [t for _, pt in new for t in self.tasks(pt)]
        failed = set(evaluate(tasks, self.out, self.args, f"round{self.rounds:03d}"))
        for ks, pt in new:
            ts = self.tasks(pt)
            if any(t.name in failed or not t.finished() for t in ts):
                raise RuntimeError(f"evaluation of {point_name(pt)} failed; rerun with "
                                   "--retry-failed once the cause is fixed")
            res = point_result([t.folder for t in ts], self.spec["episodes"])
            res["score"] = score(res, self.spec["objective"], self.spec["episodes"])
            self.cache[ks] = dict(point=pt, result=res, round=self.rounds)
            self.order.append(ks)

    def score(self, ks):
        return self.cache[ks]["result"]["score"]

    def climb(self):
        x0 = {q["name"]: q["start"] for q in self.p}
        k0 = tuple(int(round((q["start"] - q["min"]) / q["step"])) for q in self.p)
        self.evaluate([(k0, x0)])  # x0 as given, filed under the nearest grid point
        c = k0
        path = [dict(step=0, param="start", accepted=True, **self.cache[c]["point"],
                     score=self.score(c))]
        sweep = 0
        while True:
            sweep += 1
            best_before = self.score(c)
            for j in range(len(self.p)):
                while True:
                    probes = []
                    peaks = self.spec["peaks"]
                    for d in [-p for p in range(peaks, 0, -1)] + list(range(1, peaks + 1)):
                        ks = self.moved(c, {j: d})
                        if ks != c and ks not in probes:
                            probes.append(ks)
                    self.evaluate([(ks, self.point(ks)) for ks in probes])
                    b = max(probes, key=self.score)
                    better = self.score(b) > self.score(c)
                    path.append(dict(step=len(path), param=self.p[j]["name"], accepted=better,
                                     **self.cache[b]["point"], score=self.score(b)))
                    if not better:
                        break
                    c = b
            if not self.score(c) > best_before and self.spec["pairs"]:
                b = self.pair_round(c)
                path.append(dict(step=len(path), param=b[1], accepted=b[2],
                                 **self.cache[b[0]]["point"], score=self.score(b[0])))
                if b[2]:
                    c = b[0]
            if not self.score(c) > best_before:
                break
        return c, path, sweep

    def moved(self, c, steps):
        """Grid point c moved by steps {parameter index: grid steps}, clipped to the bounds."""
        return tuple(min(max(k + steps.get(j, 0), 0), self.kmax[j]) for j, k in enumerate(c))

    def pair_round(self, c):
        """Every move of two parameters at once by +-1 .. +-pairs steps each, one round;
        returns (best probe, its parameters joined by '+', whether it beats c)."""
        n = self.spec["pairs"]
        steps = [d for d in range(-n, n + 1) if d]
        probes = {}  # grid point -> the two parameters moved (first move that reaches it)
        for i in range(len(self.p)):
            for j in range(i + 1, len(self.p)):
                for di in steps:
                    for dj in steps:
                        ks = self.moved(c, {i: di, j: dj})
                        if ks != c and ks not in probes:
                            probes[ks] = f"{self.p[i]['name']}+{self.p[j]['name']}"
        self.evaluate([(ks, self.point(ks)) for ks in probes])
        b = max(probes, key=self.score)
        return b, probes[b], self.score(b) > self.score(c)


def cmd_hillclimb(args):
    spec = load_spec(args.spec, "hillclimb")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    drl_cli.write_text(out / "spec.json", json.dumps(spec, indent=1) + "\n")
    cl = Climber(spec, out, args)
    t0 = time.monotonic()
    try:
        best, path, sweeps = cl.climb()
    except RuntimeError as ex:
        print(f"drl-sweep: {ex}", file=sys.stderr)
        return 1
    names = [q["name"] for q in spec["params"]]
    rows = []
    for i, ks in enumerate(cl.order):
        e = cl.cache[ks]
        rows.append(dict(evaluation=i + 1, round=e["round"], **e["point"], **e["result"]))
    write_rows(out / "points.csv", rows)
    write_rows(out / "path.csv", path)
    b = cl.cache[best]
    wall = sum(float(r["wall_s"]) for r in rows)
    summary = dict(scheme=spec["scheme"], objective=spec["objective"], best=b["point"],
                   best_result=b["result"], start={q["name"]: q["start"] for q in spec["params"]},
                   evaluations=len(rows), rounds=cl.rounds, sweeps=sweeps,
                   env_steps=sum(int(r["env_steps"]) for r in rows),
                   training_wall_s_sum_of_runs=round(wall, 1),
                   driver_wall_s=round(time.monotonic() - t0, 1))
    drl_cli.write_text(out / "hillclimb.json", json.dumps(summary, indent=1) + "\n")
    plot_climb(out, spec, names, rows, path)
    print(f"drl-sweep: {spec['scheme']}: best {point_name(b['point'])} "
          f"({spec['objective']} {b['result'][OBJECTIVES[spec['objective']][0]]}) after "
          f"{len(rows)} evaluations in {cl.rounds} rounds, {sweeps} sweep(s); "
          f"{out / 'points.csv'}, {out / 'path.csv'}")
    return 0


def plot_climb(out, spec, names, rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 1 + len(names), figsize=(4.2 * (1 + len(names)), 3.8))
    sc = [r["score"] for r in rows]
    axes[0].plot(range(1, len(sc) + 1), sc, "o", ms=3, color="grey", label="evaluated")
    axes[0].plot(range(1, len(sc) + 1), [max(sc[:i + 1]) for i in range(len(sc))], color="C0",
                 label="best so far")
    axes[0].set_xlabel("evaluation")
    axes[0].set_ylabel(f"objective ({spec['objective']}, higher is better)")
    axes[0].legend(fontsize=7)
    axes[0].grid(alpha=0.3)
    acc = [p for p in path if p["accepted"]]
    for ax, n in zip(axes[1:], names):
        ax.plot([r[n] for r in rows], sc, "o", ms=3, color="grey")
        ax.plot([p[n] for p in acc], [p["score"] for p in acc], "-o", color="C1", ms=4,
                label="accepted path")
        ax.set_xlabel(n)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"hill climbing, {spec['problem']} {spec['scheme']}", fontsize=10)
    fig.tight_layout()
    drl_cli.savefig(fig, out / "hillclimb.png", dpi=200)
    drl_cli.savefig(fig, out / "hillclimb.pdf")
    plt.close(fig)


def cmd_optimize(args):
    from decrl.optimize import cmd_optimize as run
    return run(args)


def cmd_final(args):
    from decrl.optimize import cmd_final as run
    return run(args)


def cmd_check(args):
    """The slurm gather step: every task's experiment finished?"""
    bad = 0
    for line in Path(args.tasks).read_text().splitlines():
        cmd = shlex.split(line)
        folder = Path(cmd[cmd.index("--out") + 1])
        try:
            ok = json.loads((folder / "manifest.json").read_text()).get("status") == "complete"
        except (OSError, ValueError):
            ok = False
        if not ok:
            print(f"not finished: {folder}")
            bad += 1
    print(f"gather: {bad} unfinished")
    return 1 if bad else 0


@drl_cli.command("drl-sweep")
def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["check"]:  # the slurm gather job's own step, not for people
        c = argparse.ArgumentParser(prog="drl-sweep check")
        c.add_argument("tasks")
        return cmd_check(c.parse_args(argv[1:]))
    ap = argparse.ArgumentParser(prog="drl-sweep", description=" ".join(
                                     __doc__.split("\n\n")[0].split()),
                                 epilog="Spec format: tools/README.md (drl-sweep).")
    sub = ap.add_subparsers(dest="cmd", required=True, metavar="COMMAND")
    for name, fn, h in (("run", cmd_run, "every point of a [grid], per scheme (results.csv)"),
                        ("hillclimb", cmd_hillclimb, "the authors' hill-climbing search"),
                        ("optimize", cmd_optimize,
                         "model-based search with Optuna (TPE, CMA-ES, random; decrl.optimize)"),
                        ("final", cmd_final, "a finished search's best points again on fresh "
                                             "seeds (final.csv; decrl.optimize)")):
        p = sub.add_parser(name, help=h, description=h)
        p.add_argument("spec", metavar="SPEC.toml")
        if name == "final":
            p.add_argument("--top", type=int, default=3, help="points to re-evaluate (3)")
            p.add_argument("--final-seeds", type=int, nargs="+", default=[1001, 1002, 1003, 1004],
                           metavar="SEED", help="fresh seeds (default 1001-1004)")
            p.add_argument("--final-runs", type=int, default=25, metavar="N",
                           help="runs per fresh seed (default 25)")
            p.add_argument("--validation-seeds", type=int, nargs="+", metavar="SEED",
                           help="first train the --top points on these seeds (validation.csv) "
                                "and pick the best there (default: the search's best)")
        p.add_argument("--out", required=True, metavar="DIR",
                       help="output folder; rerun with the same DIR to resume")
        p.add_argument("--backend", choices=("local", "slurm"), default="local")
        p.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                       help="local: evaluations at once (default: the cores)")
        p.add_argument("--retry-failed", action="store_true",
                       help="run again the evaluations that failed before")
        g = p.add_argument_group("slurm backend (passed to sbatch)")
        g.add_argument("--partition")
        g.add_argument("--account")
        g.add_argument("--time", help="per task, e.g. 00:30:00")
        g.add_argument("--mem", help="per task, e.g. 1G")
        g.add_argument("--throttle", type=int, default=0,
                       help="at most this many array tasks at once (--array=...%%K)")
        g.add_argument("--cpus", type=int, default=1,
                       help="CPUs per task (drl-train --jobs inside it; default 1)")
        p.set_defaults(fn=fn)
    args = ap.parse_args(argv)
    if getattr(args, "jobs", 1) < 1:
        ap.error("--jobs wants an integer >= 1")
    try:
        progress_interval()  # checked like an option, before any work
    except RuntimeError as ex:
        print(f"drl-sweep: {ex}", file=sys.stderr)
        return 2
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, _stop_on_signal)
    try:
        return args.fn(args)
    except SpecError as ex:
        print(f"drl-sweep: {args.spec}: {ex}", file=sys.stderr)
        return 2
    except drl_logs.LogError as ex:
        print(f"drl-sweep: {ex}", file=sys.stderr)
        return 1
    except RuntimeError as ex:
        print(f"drl-sweep: {ex}", file=sys.stderr)
        return 1
    except (Interrupted, KeyboardInterrupt):
        what = (f"stopped by {signal.Signals(Stopped.seen).name}" if Stopped.seen
                else "interrupted")
        print(f"drl-sweep: {what}; the evaluations that were running are not marked "
              f"failed: rerun with --out {args.out} to go on", file=sys.stderr)
        return 128 + Stopped.seen if Stopped.seen else 130


if __name__ == "__main__":
    # Through the package's module, not this __main__ copy: decrl.optimize raises the
    # package module's SpecError, which main must be the one to catch.
    from decrl.tools.sweep import main as package_main
    sys.exit(package_main())
