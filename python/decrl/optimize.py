"""drl-sweep optimize: model-based search over drl-train's parameters with Optuna.

    drl-sweep optimize SPEC.toml [--backend local|slurm] --out DIR

The spec has one [optimize] table and [[param]] entries:

    [optimize]
    problem = "mcar3d"      scheme = "drl"      preset = "paper" (default)
    runs = 25               episodes = 300      seeds = [1] (the seeds of every trial, pooled)
    objective = "final_index"   (final_index, final_joint: maximised; ttt_index, ttt_joint:
                                 time to threshold, minimised; best_policy: the greedy score,
                                 % goals, of each evaluation's best run by drl-eval
                                 --experiment, maximised: the paper's best of 25 for ball
                                 pushing; eval_episodes = 1000, select_episodes = 100)
    trials = 100            parallel = 2 (trials evaluated at once: one batch per round)
    sampler = "tpe"         (tpe, cmaes, random)      sampler_seed = 0
    final_top = 3           final_seeds = [1001, 1002, 1003, 1004]  final_runs = 25: after the
                            search, the best final_top distinct trials trained again on these
                            seeds (never the search's), final_runs runs each, reported with
                            intervals in DIR/final.csv (final_top = 0: none)
    validation_seeds = [2001, 2002, 2003, 2004] (optional; none by default): the best final_top
                            trials first trained on these seeds (DIR/validation.csv), and the
                            best of them there is the study's pick, reported on final_seeds;
                            without it the pick is the search's best trial. Selecting among the
                            few best on seeds the report does not use keeps the final numbers
                            honest, while a point that scored well by luck, or diverges now and
                            then, can still lose the pick.
    pruner = "percentile"   (optional; "none" by default) prune_runs = 5  prune_keep = 50
                            prune_startup = 10: each trial first trains the first prune_runs
                            runs of every seed (drl-train --stop-after); their mean final
                            performance is its intermediate value, and a trial outside the best
                            prune_keep percent of the finished trials there (Optuna's
                            PercentilePruner, once prune_startup trials finished) is PRUNED;
                            the others train their remaining runs (drl-train --resume), so a
                            kept trial's experiment and score are those of an unpruned study.
                            Objectives final_index and final_joint only.
    options = { features = "tiles" }  (optional: drl-train options every trial and every
                            re-evaluation runs with, checked together with each parameter)

    [[param]]
    name = "alpha"  low = 0.05  high = 0.5  log = false  (type = "float" by default)
                    start = 0.5 (optional: trial 0's value, a search from a given start)
    [[param]]
    name = "lambda" type = "choice"  choices = [0.9, 0.95]
    (type = "int" for integers between low and high)

The study lives in DIR/study.journal (Optuna's journal file: no database server). This driver
asks the sampler for `parallel` trials at a time, runs each as one drl-train experiment folder
per seed (DIR/trials/trial_NNNN/seedS) through the sweep's runner (local processes or one
Slurm job array per batch), and tells the sampler the scores, in trial order, so that one spec
with one sampler seed gives the same trials on either backend. A killed study resumes with the
same --out: finished trials are kept, trials that were asked but never told are evaluated
again from their folders (drl-train experiments that had finished are not rerun), and the
sampler goes on from its state saved after each batch's asks (DIR/sampler.pickle), so the
resumed study asks the trials an uninterrupted one asks.

Writes DIR/results.csv (every trial: parameters, results, score, cost), DIR/best.json (the
best trial's parameters and results, the search's cost), DIR/history.png (objective per trial
and best so far) and DIR/importance.png (the parameters' importance by PED-ANOVA, Optuna's own
evaluator that needs no scikit-learn), each with a PDF beside it.
"""
from __future__ import annotations

import json
import os
import sys
import time
from pathlib import Path

from decrl.tools import sweep as sw
from decrl import cli as drl_cli

SAMPLERS = ("tpe", "cmaes", "random")
PARAM_TYPES = ("float", "int", "choice")
STUDY = "drl-sweep-optimize"


def load_spec(path):
    """The spec as a dict; SpecError naming the key for anything that cannot run."""
    spec = sw.read_toml(path)
    if not (sw.bin_dir() / "drl-train").exists():
        raise sw.SpecError(f"{sw.bin_dir() / 'drl-train'} missing: build first (make)")
    sw._unknown(spec, {"optimize", "param"}, "spec")
    if "optimize" not in spec:
        raise sw.SpecError("optimize: missing table [optimize]")
    t = spec["optimize"]
    sw._unknown(t, {"problem", "scheme", "runs", "episodes", "seed", "seeds", "preset",
                    "objective", "trials", "parallel", "sampler", "sampler_seed", "final_top",
                    "final_seeds", "final_runs", "validation_seeds", "options", "eval_episodes",
                    "select_episodes", "pruner", "prune_runs", "prune_keep", "prune_startup"},
               "optimize")
    out = sw._common(t, "optimize", "scheme")
    out["scheme"] = sw._want(t, "scheme", "str", "optimize")
    out["objective"] = sw._want(t, "objective", "str", "optimize", False, "final_index")
    if out["objective"] not in sw.OBJECTIVES:
        raise sw.SpecError(f"optimize.objective: '{out['objective']}' is not one of "
                           f"{', '.join(sw.OBJECTIVES)}")
    sw.eval_settings(t, out, "optimize")
    for k, default in (("trials", None), ("parallel", 1), ("sampler_seed", 0)):
        out[k] = sw._want(t, k, "int", "optimize", default is None, default)
    if out["trials"] < 1:
        raise sw.SpecError(f"optimize.trials: wants an integer >= 1, got {out['trials']}")
    if out["parallel"] < 1:
        raise sw.SpecError(f"optimize.parallel: wants an integer >= 1, got {out['parallel']}")
    if out["sampler_seed"] < 0:
        raise sw.SpecError("optimize.sampler_seed: wants a non-negative integer")
    # the honest final numbers: the best few trials again, on seeds the search never used
    out["final_top"] = sw._want(t, "final_top", "int", "optimize", False, 3)
    if out["final_top"] < 0:
        raise sw.SpecError("optimize.final_top: wants an integer >= 0 (0: no re-evaluation)")
    fs = check_seed_list(t.get("final_seeds", [1001, 1002, 1003, 1004]), "optimize.final_seeds",
                         [(out["seeds"], "optimize.seeds")],
                         "the re-evaluation wants seeds the search never saw")
    out["final_seeds"] = fs
    if "validation_seeds" in t:  # only when given: a study without it keeps its spec.json
        out["validation_seeds"] = check_validation_seeds(
            t["validation_seeds"], out["seeds"], fs, "optimize.validation_seeds")
    out["final_runs"] = sw._want(t, "final_runs", "int", "optimize", False, 25)
    if out["final_runs"] < 1:
        raise sw.SpecError("optimize.final_runs: wants an integer >= 1 (runs per fresh seed)")
    out["sampler"] = sw._want(t, "sampler", "str", "optimize", False, "tpe")
    if out["sampler"] not in SAMPLERS:
        raise sw.SpecError(f"optimize.sampler: '{out['sampler']}' is not one of "
                           f"{', '.join(SAMPLERS)}")
    check_pruner(t, out)
    sw.check_scheme(out, out["scheme"], "optimize.scheme")
    sw.check_options(out, out["scheme"], "optimize")
    params = spec.get("param")
    if not isinstance(params, list) or not params:
        raise sw.SpecError("param: missing [[param]] entries (name, low, high or choices)")
    out["params"] = []
    for i, p in enumerate(params):
        where = f"param[{i}]"
        sw._unknown(p, {"name", "low", "high", "log", "type", "choices", "start"}, where)
        q = dict(name=sw._want(p, "name", "str", where))
        where = f"param[{i}] ({q['name']})"
        if any(x["name"] == q["name"] for x in out["params"]):
            raise sw.SpecError(f"{where}.name: '{q['name']}' given twice")
        q["type"] = sw._want(p, "type", "str", where, False, "float")
        if q["type"] not in PARAM_TYPES:
            raise sw.SpecError(f"{where}.type: '{q['type']}' is not one of "
                               f"{', '.join(PARAM_TYPES)}")
        if q["type"] == "choice":
            for k in ("low", "high", "log"):
                if k in p:
                    raise sw.SpecError(f"{where}.{k}: not for type = \"choice\" (give choices)")
            ch = p.get("choices")
            if (not isinstance(ch, list) or not ch or not all(
                    isinstance(v, (int, float, str)) and not isinstance(v, bool) for v in ch)):
                raise sw.SpecError(f"{where}.choices: wants a non-empty list of numbers or "
                                   "strings")
            if len(set(map(sw.fmt_value, ch))) != len(ch):
                raise sw.SpecError(f"{where}.choices: repeated values")
            q["choices"] = ch
            probe = ch
        else:
            if "choices" in p:
                raise sw.SpecError(f"{where}.choices: only for type = \"choice\"")
            kind = "int" if q["type"] == "int" else "num"
            q["low"] = sw._want(p, "low", kind, where)
            q["high"] = sw._want(p, "high", kind, where)
            q["log"] = p.get("log", False)
            if not isinstance(q["log"], bool):
                raise sw.SpecError(f"{where}.log: wants true or false, got {q['log']!r}")
            if not q["low"] < q["high"]:
                raise sw.SpecError(f"{where}.high: wants high > low, got low {q['low']}, "
                                   f"high {q['high']}")
            if q["log"] and q["low"] <= 0:
                raise sw.SpecError(f"{where}.low: wants low > 0 for log = true")
            probe = [q["low"], q["high"]]
        if "start" in p:  # the first trial's value (a search from a given start)
            v = p["start"]
            ok = (v in q["choices"]) if q["type"] == "choice" else (
                isinstance(v, (int, float)) and not isinstance(v, bool)
                and (q["type"] != "int" or isinstance(v, int)) and q["low"] <= v <= q["high"])
            if not ok:
                raise sw.SpecError(f"{where}.start: {v!r} is not " + (
                    "one of the choices" if q["type"] == "choice" else
                    f"{'an integer ' if q['type'] == 'int' else 'a number '}in [low, high] = "
                    f"[{q['low']}, {q['high']}]"))
            q["start"] = v
        for v in probe:
            sw.check_option(out["problem"], out["scheme"], out["preset"], q["name"], v,
                            f"param.{q['name']}", sw.option_args(out))
        out["params"].append(q)
    if len(out["params"]) > 1:
        sw.check_together(out, out["scheme"], {q["name"]: q["start"] if "start" in q else
                                               q["choices"][0] if q["type"] == "choice" else
                                               q["low"] for q in out["params"]}, "param")
    return out


PRUNERS = ("none", "percentile")
PRUNABLE = ("final_index", "final_joint")  # objectives with a value per run (run records)


def check_pruner(t, out):
    """pruner = "percentile": each trial's first prune_runs runs of every seed are trained
    first; their mean is the trial's intermediate value, and a trial below the best prune_keep
    percent of the trials before it at that point (after prune_startup trials) is pruned there;
    the others train their remaining runs (drl-train --stop-after, then --resume). Only the
    final performance objectives have a per-run value to judge by. The keys go into the spec
    only when a pruner is given (a study without one keeps its spec.json)."""
    pr = sw._want(t, "pruner", "str", "optimize", False, "none")
    if pr not in PRUNERS:
        raise sw.SpecError(f"optimize.pruner: '{pr}' is not one of {', '.join(PRUNERS)}")
    keys = ("prune_runs", "prune_keep", "prune_startup")
    if pr == "none":
        given = [k for k in keys if k in t]
        if given:
            raise sw.SpecError(f"optimize.{given[0]}: only with pruner = \"percentile\"")
        return
    if out["objective"] not in PRUNABLE:
        raise sw.SpecError(f"optimize.pruner: the objective {out['objective']} has no per-run "
                           "value to prune on (use final_index or final_joint)")
    out["pruner"] = pr
    if out["runs"] < 2:
        raise sw.SpecError(f"optimize.pruner: needs runs >= 2 (a trial's first prune_runs "
                           f"runs decide whether it trains the rest), got runs = {out['runs']}")
    out["prune_runs"] = sw._want(t, "prune_runs", "int", "optimize", False, 5)
    if not 1 <= out["prune_runs"] < out["runs"]:
        given = "" if "prune_runs" in t else " (its default)"
        raise sw.SpecError(f"optimize.prune_runs: wants an integer in 1..{out['runs'] - 1} "
                           f"(fewer than runs = {out['runs']}), got {out['prune_runs']}{given}")
    keep = sw._want(t, "prune_keep", "num", "optimize", False, 50)
    if not 0 < keep < 100:
        raise sw.SpecError(f"optimize.prune_keep: wants a percentage in (0, 100), got {keep}")
    out["prune_keep"] = keep
    out["prune_startup"] = sw._want(t, "prune_startup", "int", "optimize", False, 10)
    if out["prune_startup"] < 0 or ("prune_startup" in t and
                                    out["prune_startup"] >= out["trials"]):
        raise sw.SpecError(f"optimize.prune_startup: wants an integer in 0..{out['trials'] - 1} "
                           f"(the trials never pruned; trials = {out['trials']}), got "
                           f"{out['prune_startup']}")


def pruner_of(spec):
    optuna = _optuna()
    if spec.get("pruner", "none") == "none":
        return optuna.pruners.NopPruner()
    return optuna.pruners.PercentilePruner(spec["prune_keep"],
                                           n_startup_trials=spec["prune_startup"])


def _optuna():
    import optuna
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna


def sampler_of(spec):
    optuna = _optuna()
    s, seed = spec["sampler"], spec["sampler_seed"]
    if s == "tpe":
        return optuna.samplers.TPESampler(seed=seed)
    if s == "cmaes":
        return optuna.samplers.CmaEsSampler(seed=seed, warn_independent_sampling=False)
    return optuna.samplers.RandomSampler(seed=seed)


SAMPLER_STATE = "sampler.pickle"
LOCK_GRACE_S = 30  # a journal lock older than this is a killed driver's (writes take ms)


def lock_grace_s():
    """DRL_SWEEP_LOCK_GRACE_S (seconds, 3..86400; default LOCK_GRACE_S): how long a study's
    journal lock may stand unchanged before a driver takes it as a killed one's."""
    v = os.environ.get("DRL_SWEEP_LOCK_GRACE_S")
    if v is None:
        return LOCK_GRACE_S
    try:
        g = int(v)
    except ValueError:
        g = 0
    if not 3 <= g <= 86400:
        raise RuntimeError(f"DRL_SWEEP_LOCK_GRACE_S: '{v}' is not a whole number of seconds "
                           "in 3..86400")
    return g


def start_point(spec):
    """The params' given starts (trial 0 of a new study), {} when none gives one."""
    return {q["name"]: q["start"] for q in spec["params"] if "start" in q}


def asked_trials(study, deepcopy=False):
    """The trials asked so far, in trial order (an enqueued point not yet asked is not one)."""
    S = _optuna().trial.TrialState
    return sorted((t for t in study.get_trials(deepcopy=deepcopy) if t.state != S.WAITING),
                  key=lambda t: t.number)


def save_sampler(study, out):
    """The sampler as it is after the asks of a batch, with the number of trials asked so far
    (Optuna's own way to resume a seeded sampler: pickle it). Written before the batch runs,
    so a driver killed at any later point resumes from the state an uninterrupted one goes
    on from: the same trials either way."""
    import pickle
    n = len(asked_trials(study))
    with drl_cli.atomic(Path(out) / SAMPLER_STATE, "wb") as f:
        pickle.dump({"trials": n, "sampler": study.sampler}, f)


def restore_sampler(study, spec, out, dists):
    """A resumed study's sampler: the one saved after the asks of the last batch that ran.
    When the driver was killed after asking the next batch but before saving (its trials are
    in the journal), the saved sampler asks that batch again on a copy of the history it was
    asked from, which must give the journal's points; that leaves it where an uninterrupted
    driver's is, and completes a trial whose parameters were not all written yet. Without a
    usable state (a study from an older drl-sweep, a lost or damaged file, a replay that does
    not agree) the sampler is seeded from the sampler seed and the trial count instead, so
    the study does not ask its first points again, and says that its later trials differ from
    an uninterrupted study's."""
    import pickle
    trials = asked_trials(study, deepcopy=True)
    n = len(trials)
    if n == 0:
        return
    why = None
    try:
        with open(Path(out) / SAMPLER_STATE, "rb") as f:
            saved = pickle.load(f)
        ns = saved.get("trials") if isinstance(saved, dict) else None
        if not isinstance(ns, int) or not 0 <= ns <= n:
            why = "it is not this study's sampler state"
        elif ns == n:
            study.sampler = saved["sampler"]
            return
        else:
            why = replay_asks(study, saved["sampler"], trials, ns, spec, dists)
            if why is None:
                study.sampler = saved["sampler"]
                return
    except FileNotFoundError:
        why = "there is none: a study from an older drl-sweep, or the file was removed"
    except Exception as ex:  # a damaged or foreign file: the study goes on without it
        why = f"it cannot be read: {type(ex).__name__}: {ex}"
    seed = (spec["sampler_seed"] * 1_000_003 + n) % 2**32
    study.sampler = sampler_of(dict(spec, sampler_seed=seed))
    print(f"drl-sweep: optimize: {out}: the sampler's saved state is not used ({why}); the "
          f"trials from {n} on are drawn with sampler seed {seed}, so they differ from an "
          "uninterrupted study's", file=sys.stderr)


def replay_asks(study, sampler, trials, ns, spec, dists):
    """Asks trials ns.. again with sampler (saved before they were asked) on an in-memory copy
    of trials 0..ns-1, checking each point against the journal's and writing the parameters
    a trial killed while being asked is missing. None when it agreed, else why not."""
    optuna = _optuna()
    S = optuna.trial.TrialState
    if any(t.state in (S.RUNNING, S.WAITING) for t in trials[:ns]):
        return "trials before the last batch were never told"
    copy = optuna.create_study(sampler=sampler, direction="maximize")
    copy.add_trials(trials[:ns])
    starts = start_point(spec)
    if ns == 0 and starts:
        copy.enqueue_trial(starts)
    fill = []
    for t in trials[ns:]:
        again = copy.ask(dists)
        if any(again.params[k] != v for k, v in t.params.items()):
            return f"asked again, trial {t.number} is another point than the journal's"
        missing = [k for k in dists if k not in t.params]
        if missing and t.state != S.RUNNING:
            return f"trial {t.number} was told without all its parameters"
        fill += [(t, k, again.params[k]) for k in missing]
    storage = study._storage  # the parameters of a trial killed while being asked
    for t, k, v in fill:
        storage.set_trial_param(t._trial_id, k, dists[k].to_internal_repr(v), dists[k])
    return None


def distributions(spec):
    d = _optuna().distributions
    out = {}
    for q in spec["params"]:
        if q["type"] == "choice":
            out[q["name"]] = d.CategoricalDistribution(q["choices"])
        elif q["type"] == "int":
            out[q["name"]] = d.IntDistribution(q["low"], q["high"], log=q["log"])
        else:
            out[q["name"]] = d.FloatDistribution(float(q["low"]), float(q["high"]), log=q["log"])
    return out


def open_study(spec, out):
    optuna = _optuna()
    from optuna.storages import JournalStorage
    from optuna.storages.journal import JournalFileBackend, JournalFileSymlinkLock
    # An absolute path: the lock is a symbolic link to the journal, and Optuna tells a stale
    # lock (a driver killed while writing) by the age of what the link points to; a relative
    # target resolves from the link's own folder, points nowhere, and the next driver would
    # wait for that lock for ever instead of taking it over after lock_grace_s().
    journal = (Path(out) / "study.journal").resolve()
    lock = Path(str(journal) + ".lock")
    if lock.is_symlink() and not lock.exists():  # points nowhere: an older driver's, killed
        lock.unlink(missing_ok=True)
        print(f"drl-sweep: optimize: {lock}: a lock left by a killed driver (its link points "
              "nowhere): removed", file=sys.stderr)
    try:
        storage = JournalStorage(JournalFileBackend(
            str(journal), lock_obj=JournalFileSymlinkLock(str(journal), lock_grace_s())))
        study = optuna.create_study(study_name=STUDY, storage=storage, sampler=sampler_of(spec),
                                    pruner=pruner_of(spec), direction="maximize",
                                    load_if_exists=True)
    except (ValueError, KeyError, TypeError) as ex:  # a line that is not a journal entry
        raise RuntimeError(f"{journal}: not a readable Optuna journal ({type(ex).__name__}: "
                           f"{ex}); each line is one JSON entry: a line cut short or added by "
                           "hand stops the study from loading (keep a copy, then remove that "
                           "line to resume), or give a new --out") from None
    return study


def trial_tasks(out, spec, number, params):
    tasks = []
    for seed in spec["seeds"]:
        t = sw.Task(out, spec, spec["scheme"], params, seed)
        t.folder = Path(out) / "trials" / f"trial_{number:04d}" / f"seed{seed}"
        t.name = f"trial_{number:04d}/seed{seed}"
        tasks.append(t)
    return tasks


def prune_first(study, spec, out, args, trials, round_name):
    """The pruner's first round: every trial's first prune_runs runs (of each seed), their
    mean reported as the trial's intermediate value at step prune_runs, in trial order; the
    pruned ones told PRUNED, a failed one FAIL. Returns the trials to finish."""
    optuna = _optuna()
    k = spec["prune_runs"]
    key = spec["objective"]
    tasks = {tr.number: trial_tasks(out, spec, tr.number, tr.params) for tr in trials}
    for ts in tasks.values():
        for t in ts:
            t.stop_after = k
    failed = set(sw.evaluate([t for ts in tasks.values() for t in ts], out, args,
                             round_name + "-first"))
    keep = []
    # what was reported before (a resumed driver may have reported a trial before it was
    # killed); each trial's own entry is the only one the loop changes
    reported = {f.number: f.intermediate_values for f in study.get_trials(deepcopy=False)}
    for tr in sorted(trials, key=lambda t: t.number):
        ts = tasks[tr.number]
        if any(t.name in failed or not t.finished() for t in ts):
            study.tell(tr.number, state=optuna.trial.TrialState.FAIL)
            continue
        vals = [r[key] for t in ts for r in t.first_runs(k)]
        value = sum(vals) / len(vals)
        live = tr if hasattr(tr, "report") else optuna.trial.Trial(study, tr._trial_id)
        if k not in reported.get(tr.number, {}):
            live.report(value, k)
        if live.should_prune():
            study.tell(tr.number, state=optuna.trial.TrialState.PRUNED)
        else:
            keep.append(tr)
    return keep


def run_batch(study, spec, out, args, trials, round_name):
    """Evaluates the trials (asked, not told) as one round and tells their scores in trial
    order; a failed evaluation makes its trial FAIL. With a pruner, the first runs of every
    trial come first (prune_first) and only the trials it keeps train the rest."""
    optuna = _optuna()
    if spec.get("pruner", "none") != "none":
        trials = prune_first(study, spec, out, args, trials, round_name)
    tasks = {tr.number: trial_tasks(out, spec, tr.number, tr.params) for tr in trials}
    failed = set(sw.evaluate([t for ts in tasks.values() for t in ts], out, args, round_name))
    for tr in sorted(trials, key=lambda t: t.number):
        ts = tasks[tr.number]
        if any(t.name in failed or not t.finished() for t in ts):
            study.tell(tr.number, state=optuna.trial.TrialState.FAIL)
            continue
        res = sw.point_result([t.folder for t in ts], spec["episodes"])
        sc = sw.score(res, spec["objective"], spec["episodes"])
        study.tell(tr.number, sc)
    return failed


def restore_missing(study, spec, out, args):
    """Finished trials whose experiment folders are gone (moved, deleted) are trained again
    from their recorded parameters before anything reads them: the same seeds give the same
    runs, so results.csv and the sampler's history stay as they were. Their values in the
    journal are kept."""
    S = _optuna().trial.TrialState
    tasks = []
    for tr in study.get_trials(deepcopy=False, states=(S.COMPLETE,)):
        ts = [t for t in trial_tasks(out, spec, tr.number, tr.params) if not t.finished()]
        tasks += ts
    if not tasks:
        return
    print(f"drl-sweep: optimize: {len(tasks)} experiment folder(s) of finished trials missing "
          f"or incomplete ({', '.join(t.name for t in tasks[:4])}"
          + (", ..." if len(tasks) > 4 else "") + "): trained again", file=sys.stderr)
    failed = sw.evaluate(tasks, out, args, "restore")
    if failed:
        raise RuntimeError(f"the finished trials' experiments {', '.join(failed)} could not be "
                           f"trained again; see {Path(out) / 'logs'}")


class _Asked:
    """A trial asked by an earlier, killed driver: its number and parameters."""

    def __init__(self, ft):
        self.number, self.params, self._trial_id = ft.number, ft.params, ft._trial_id


def check_seed_list(vs, where, others, why):
    """vs as a list: non-empty, non-negative integers, none repeated and none of the seeds of
    others ((seeds, their name) pairs; why says what the disjointness is for); SpecError
    naming where."""
    if (not isinstance(vs, list) or not vs or not all(
            isinstance(x, int) and not isinstance(x, bool) and x >= 0 for x in vs)):
        raise sw.SpecError(f"{where}: wants a non-empty list of non-negative integers")
    if len(set(vs)) != len(vs):
        raise sw.SpecError(f"{where}: repeated seeds")
    for other, what in others:
        used = sorted(set(vs) & set(other))
        if used:
            raise sw.SpecError(f"{where}: {', '.join(map(str, used))} also in {what} ({why})")
    return list(vs)


def check_validation_seeds(vs, seeds, final_seeds, where):
    """The validation seeds: check_seed_list, none of the search's seeds or of the final
    ones."""
    return check_seed_list(vs, where, [(seeds, "the search's seeds"),
                                       (final_seeds, "the final seeds")],
                           "the pick wants seeds neither the search nor the report uses")


def cmd_optimize(args):
    spec = load_spec(args.spec)
    optuna = _optuna()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    spec_file = out / "spec.json"
    if spec_file.exists():
        try:
            old = json.loads(spec_file.read_text())
        except (OSError, ValueError) as ex:
            raise RuntimeError(f"{spec_file}: the study's spec cannot be read ({ex}), so whether "
                               f"{args.spec} is the same study cannot be told: give a new --out "
                               "or put back the study's own spec.json") from None
        if old != json.loads(json.dumps(spec)):
            raise sw.SpecError(f"{out} holds a study of another spec ({spec_file}); give a new "
                               "--out, or the same spec to resume")
    drl_cli.write_text(spec_file, json.dumps(spec, indent=1) + "\n")
    study = open_study(spec, out)
    dists = distributions(spec)
    t0 = time.monotonic()
    S = optuna.trial.TrialState
    restore_sampler(study, spec, out, dists)
    restore_missing(study, spec, out, args)
    # trials asked by a killed driver and never told: evaluate them first
    pending = []
    for ft in study.get_trials(deepcopy=False, states=(S.RUNNING,)):
        if set(ft.params) == set(dists):
            pending.append(_Asked(ft))
            continue
        # killed while asking: the trial is in the journal without all its parameters, so it
        # cannot be trained as asked; it fails, and an enqueued point (the start) is asked again
        study.tell(ft.number, state=S.FAIL)
        fixed = ft.system_attrs.get("fixed_params")
        if fixed:
            study.enqueue_trial(fixed)
        print(f"drl-sweep: optimize: trial {ft.number} was being asked when the driver was "
              "killed (its parameters are not all in the journal): marked failed"
              + (", its fixed point asked again" if fixed else ""), file=sys.stderr)
    done = len(study.get_trials(deepcopy=False, states=(S.COMPLETE, S.FAIL, S.PRUNED)))
    if done or pending:
        print(f"drl-sweep: optimize: resuming {out}: {done} trial(s) finished, "
              f"{len(pending)} to finish", file=sys.stderr)
    starts = start_point(spec)
    if not study.get_trials(deepcopy=False):  # a new study
        if starts:
            study.enqueue_trial(starts)  # trial 0 at the given start; the sampler the rest
        save_sampler(study, out)  # the state its first batch is asked from
    rnd = 0
    cache = {}
    if pending:
        rnd += 1
        run_batch(study, spec, out, args, pending, f"resume{rnd:03d}")
    while True:  # (an enqueued start is WAITING until asked: not counted as a trial yet)
        n = len(study.get_trials(deepcopy=False, states=(S.COMPLETE, S.FAIL, S.PRUNED,
                                                          S.RUNNING)))
        if n >= spec["trials"]:
            break
        k = min(spec["parallel"], spec["trials"] - n)
        batch = [study.ask(dists) for _ in range(k)]
        save_sampler(study, out)
        rnd += 1
        first = batch[0].number
        run_batch(study, spec, out, args, batch, f"trials{first:04d}")
        best = _best(study)
        print(f"drl-sweep: optimize: {n + k} of {spec['trials']} trials"
              + (f", best {best.value:.2f} (trial {best.number})" if best else ""),
              file=sys.stderr)
        # results.csv and best.json as they stand, after every batch: a study stopped early
        # is readable (and drl-sweep final re-evaluates its best points)
        write_summary(study, spec, out, write_results(study, spec, out, cache), t0)
    rows = write_results(study, spec, out, cache)
    best = _best(study)
    finals = final_evaluation(study, spec, out, args)
    write_summary(study, spec, out, rows, t0, finals)
    plot_history(out, spec, rows)
    plot_importance(out, spec, study)
    if best is None:
        print(f"drl-sweep: optimize: no trial finished; see {out / 'logs'}", file=sys.stderr)
        return 1
    print(f"drl-sweep: optimize {spec['scheme']}: best trial {best.number} "
          f"{sw.point_name(best.params)} (score {best.value:.4g}) of {len(rows)} trials; "
          f"{out / 'results.csv'}, {out / 'best.json'}")
    return 0


def write_summary(study, spec, out, rows, t0, finals=None):
    """best.json: the study so far (trials, failures, cost), its best trial, and the
    re-evaluation of its best points once there is one."""
    best = _best(study)
    done = [r for r in rows if r["state"] == "COMPLETE"
            or (r["state"] == "PRUNED" and r.get("env_steps") not in (None, ""))]
    summary = dict(scheme=spec["scheme"], objective=spec["objective"], sampler=spec["sampler"],
                   sampler_seed=spec["sampler_seed"], trials=len(rows),
                   trials_wanted=spec["trials"],
                   failed=sum(r["state"] not in ("COMPLETE", "RUNNING", "PRUNED") for r in rows),
                   pruned=sum(r["state"] == "PRUNED" for r in rows),
                   evaluations=sum(len(spec["seeds"]) for _ in done),
                   env_steps=sum(int(r["env_steps"]) for r in done),
                   training_wall_s_sum_of_runs=round(sum(float(r["wall_s"]) for r in done), 1),
                   cpu_s=round(sum(cpu_s(t.folder) for r in done
                                   for t in trial_tasks(out, spec, r["trial"], {})), 1),
                   driver_wall_s_this_call=round(time.monotonic() - t0, 1))
    if best is not None:
        row = next(r for r in rows if r["trial"] == best.number)
        summary.update(best_trial=best.number, best_params=best.params, best_score=best.value,
                       best_result={k: row[k] for k in row if k not in best.params})
    if finals:
        summary["final"] = finals
    drl_cli.write_text(out / "best.json", json.dumps(summary, indent=1) + "\n")


def _best(study):
    S = _optuna().trial.TrialState
    done = study.get_trials(deepcopy=False, states=(S.COMPLETE,))
    return max(done, key=lambda t: (t.value, -t.number)) if done else None


def write_results(study, spec, out, cache=None):
    """results.csv: one row per trial, in trial order. cache (a dict, trial number -> row)
    keeps the finished trials' rows between calls, so that writing it after every batch
    reads each trial's logs once."""
    names = [q["name"] for q in spec["params"]]
    rows = []
    cache = {} if cache is None else cache
    for tr in study.get_trials(deepcopy=False):
        if tr.number in cache:
            rows.append(cache[tr.number])
            continue
        row = dict(trial=tr.number, state=tr.state.name, **{n: tr.params.get(n, "") for n in names})
        if tr.state.name == "COMPLETE":
            ts = trial_tasks(out, spec, tr.number, tr.params)
            row.update(sw.point_result([t.folder for t in ts], spec["episodes"]),
                       score=tr.value)
        elif tr.state.name == "PRUNED" and tr.intermediate_values:
            step, value = max(tr.intermediate_values.items())
            ts = trial_tasks(out, spec, tr.number, tr.params)
            steps, wall = first_runs_cost([t.folder for t in ts])
            row.update(pruned_after_runs=step, first_runs_score=value, env_steps=steps,
                       wall_s=wall)
        if tr.state.name in ("COMPLETE", "FAIL", "PRUNED"):
            cache[tr.number] = row
        rows.append(row)
    cols = []
    for r in rows:
        cols += [k for k in r if k not in cols]
    rows = [{c: r.get(c, "") for c in cols} for r in rows]
    if rows:
        sw.write_rows(out / "results.csv", rows)
    return rows


def plot_history(out, spec, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ok = [r for r in rows if r["state"] == "COMPLETE"]
    fig, ax = plt.subplots(figsize=(6.5, 4))
    if ok:
        x = [r["trial"] for r in ok]
        y = [float(r["score"]) for r in ok]
        ax.plot(x, y, "o", ms=3, color="grey", label="trial")
        ax.plot(x, [max(y[:i + 1]) for i in range(len(y))], color="C0", label="best so far")
        ax.legend(fontsize=8)
    ax.set_xlabel("trial")
    ax.set_ylabel(f"objective ({spec['objective']}, higher is better)")
    ax.grid(alpha=0.3)
    ax.set_title(f"optimisation history, {spec['problem']} {spec['scheme']} "
                 f"({spec['sampler']}, seed {spec['sampler_seed']})", fontsize=9)
    fig.tight_layout()
    drl_cli.savefig(fig, out / "history.png", dpi=200)
    drl_cli.savefig(fig, out / "history.pdf")
    plt.close(fig)


def importances(study):
    """Each parameter's importance (PED-ANOVA, sums to 1), or {} when too few trials."""
    optuna = _optuna()
    S = optuna.trial.TrialState
    if len(study.get_trials(deepcopy=False, states=(S.COMPLETE,))) < 4:
        return {}
    import warnings
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # "importances will be equal" on a flat landscape
            ev = optuna.importance.PedAnovaImportanceEvaluator()
            return dict(optuna.importance.get_param_importances(study, evaluator=ev,
                                                                normalize=True))
    except (RuntimeError, ValueError, ZeroDivisionError):
        return {}


def plot_importance(out, spec, study):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    imp = importances(study)
    fig, ax = plt.subplots(figsize=(6, 0.6 * max(1, len(spec["params"])) + 1.4))
    if imp:
        names = list(imp)[::-1]
        ax.barh(names, [imp[n] for n in names], color="C0")
        ax.set_xlabel("importance (PED-ANOVA, normalised to sum 1)")
    else:
        ax.text(0.5, 0.5, "too few finished trials for importances", ha="center",
                transform=ax.transAxes)
    ax.set_title(f"parameter importance, {spec['problem']} {spec['scheme']}", fontsize=9)
    fig.tight_layout()
    drl_cli.savefig(fig, out / "importance.png", dpi=200)
    drl_cli.savefig(fig, out / "importance.pdf")
    plt.close(fig)
    drl_cli.write_text(out / "importance.json", json.dumps(imp, indent=1) + "\n")


def cpu_s(folder):
    """The experiment's CPU seconds of training; for one stopped after its first runs (a
    pruned trial), the sum of its runs' times (each run is one thread)."""
    try:
        man = json.loads((Path(folder) / "manifest.json").read_text())
    except (OSError, ValueError):
        return 0.0
    try:
        return float(man["summary"]["cpu_s"])
    except (KeyError, TypeError, ValueError):
        return first_runs_cost([folder])[1]


def first_runs_cost(folders):
    """env_steps and summed run wall times of experiments stopped after their first runs."""
    steps = wall = 0.0
    for f in folders:
        try:
            recs = json.loads((Path(f) / "manifest.json").read_text()).get("run_results", [])
        except (OSError, ValueError):
            continue
        steps += sum(r.get("env_steps", 0) for r in recs)
        wall += sum(r.get("wall_s", 0.0) for r in recs)
    return int(steps), round(wall, 3)


def final_evaluation(study, spec, out, args):
    """The best final_top distinct trials (by the search's score) trained again on
    final_seeds, seeds the search never used (reevaluate). Writes final.csv."""
    if spec["final_top"] == 0:
        return []
    S = _optuna().trial.TrialState
    done = sorted(study.get_trials(deepcopy=False, states=(S.COMPLETE,)),
                  key=lambda t: (-t.value, t.number))
    cands = [(dict(trial=t.number), f"trial_{t.number:04d}", t.params, t.value) for t in done]
    finals, _ = pick_and_report(spec, out, args, top_distinct(cands, spec["final_top"]),
                                spec.get("validation_seeds"), spec["final_seeds"],
                                spec["final_runs"])
    return finals


def pick_and_report(spec, out, args, cands, vseeds, fseeds, runs):
    """The candidates (best first by the search's score) on the final seeds (reevaluate), the
    first row the pick. With validation seeds, first on those (DIR/validation.csv): the pick is
    then the best there, and the final rows follow the validation order (failed last), each
    with its validation result. Returns the final rows and the validation rows ([] without)."""
    if not vseeds:
        return reevaluate(spec, out, args, cands, fseeds, runs), []
    vrows = reevaluate(spec, out, args, cands, vseeds, runs, stage="validation")
    val = {c[1]: r for c, r in zip(cands, vrows)}
    order = sorted(cands, key=lambda c: (val[c[1]]["status"] != "ok",
                                         -val[c[1]].get("fresh_score", 0.0)))

    def label(r):
        return dict(validation_status=r["status"],
                    validation_score=r.get("fresh_score", ""),
                    validation_final_index=r.get("fresh_final_index", ""),
                    validation_final_index_se=r.get("fresh_final_index_se", ""),
                    validation_iqm=r.get("fresh_iqm", ""))
    cands = [(dict(c[0], **label(val[c[1]])), c[1], c[2], c[3]) for c in order]
    return reevaluate(spec, out, args, cands, fseeds, runs), vrows


def top_distinct(cands, k):
    """The first k candidates (label, folder name, params, score) with distinct params."""
    top, seen = [], set()
    for c in cands:
        key = sw.point_name(c[2])
        if key not in seen:
            seen.add(key)
            top.append(c)
        if len(top) == k:
            break
    return top


def reevaluate(spec, out, args, cands, seeds, runs, stage="final"):
    """Each candidate (label dict, folder name, params, the search's score) trained again on
    seeds with `runs` runs each, as one round (DIR/STAGE/NAME/seedS); results pooled over
    those seeds with intervals over the per-run final performances (the objective's measure):
    mean +- s.e., a 95 % bootstrap interval of the mean and the IQM with its
    stratified-bootstrap interval. Writes DIR/STAGE.csv (final.csv; validation.csv) and
    returns its rows (with each candidate's cost)."""
    from decrl import logs as drl_logs
    from decrl import stats
    if not cands:
        return []
    fresh = dict(spec, seeds=seeds, runs=runs)
    tasks = {}
    for _, name, params, _ in cands:
        ts = []
        for seed in seeds:
            k = sw.Task(out, fresh, spec["scheme"], params, seed)
            k.folder = Path(out) / stage / name / f"seed{seed}"
            k.name = f"{stage}/{name}/seed{seed}"
            ts.append(k)
        tasks[name] = ts
    failed = set(sw.evaluate([k for ts in tasks.values() for k in ts], out, args, stage))
    rows = []
    key = sw.OBJECTIVES[spec["objective"]][0]
    for label, name, params, search_score in cands:
        ts = tasks[name]
        row = dict(label, **params, search_score=search_score)
        if any(k.name in failed or not k.finished() for k in ts):
            rows.append(dict(row, status="failed"))
            continue
        res = sw.point_result([k.folder for k in ts], spec["episodes"])
        g = next(iter(drl_logs.load([str(k.folder) for k in ts]).values()))
        attr = "global_return" if key.endswith("joint") else "paper_index"
        w = stats.final_window(g.nepisodes)
        per_run = getattr(g, attr)[:, -w:].mean(axis=1)
        lo, hi = stats.bootstrap_band(per_run, seed=20211206)
        m, ilo, ihi = stats.iqm_ci(per_run, strata=g.seeds, seed=20211206)
        row.update(status="ok", fresh_seeds=res["seeds"], runs=res["runs"],
                   fresh_final_index=res["final_index"], fresh_final_index_se=res["final_index_se"],
                   fresh_final_joint=res["final_joint"], fresh_final_joint_se=res["final_joint_se"],
                   fresh_ci95_mean=[round(float(lo), 4), round(float(hi), 4)],
                   fresh_iqm=round(m, 4), fresh_iqm_ci95=[round(ilo, 4), round(ihi, 4)],
                   fresh_ttt_index=res["ttt_index"], fresh_ttt_joint=res["ttt_joint"],
                   fresh_score=sw.score(res, spec["objective"], spec["episodes"]),
                   env_steps=res["env_steps"], wall_s=res["wall_s"],
                   cpu_s=round(sum(cpu_s(k.folder) for k in ts), 1))
        rows.append(row)
    cols = []
    for r in rows:
        cols += [c for c in r if c not in cols]
    sw.write_rows(Path(out) / f"{stage}.csv", [{c: r.get(c, "") for c in cols} for r in rows])
    return rows


def cmd_final(args):
    """drl-sweep final SPEC.toml --out DIR: the honest final numbers of a finished search in
    DIR (a hill climb's points.csv or a study's results.csv): its best --top distinct points
    trained again on --final-seeds, never the search's; DIR/final.csv and DIR/final.json
    (with the search's cost and the re-evaluation's)."""
    import csv
    text = sw.read_toml(args.spec)
    out = Path(args.out)
    if "optimize" in text:
        spec, table = load_spec(args.spec), out / "results.csv"
    elif "hillclimb" in text:
        spec, table = sw.load_spec(args.spec, "hillclimb"), out / "points.csv"
    else:
        raise sw.SpecError("spec: neither [optimize] nor [hillclimb]: no search to finish")
    if not table.exists():
        raise RuntimeError(f"{table} missing: run the search first (drl-sweep "
                           f"{'optimize' if 'optimize' in text else 'hillclimb'})")
    seeds = list(dict.fromkeys(args.final_seeds))
    if any(x < 0 for x in seeds):
        raise sw.SpecError("--final-seeds: wants non-negative integers")
    used = sorted(set(seeds) & set(spec["seeds"]))
    if used:
        raise sw.SpecError(f"--final-seeds: {', '.join(map(str, used))} also in the search's "
                           "seeds (the re-evaluation wants seeds the search never saw)")
    if args.top < 1:
        raise sw.SpecError("--top: wants an integer >= 1")
    names = [q["name"] for q in spec["params"]]
    rows = [r for r in csv.DictReader(open(table)) if r.get("state", "COMPLETE") == "COMPLETE"]
    idx = "trial" if "optimize" in text else "evaluation"
    rows.sort(key=lambda r: (-float(r["score"]), int(r[idx])))
    cands = [({idx: int(r[idx])}, f"{idx}_{int(r[idx]):04d}",
              {n: _number(r[n]) for n in names}, float(r["score"])) for r in rows]
    if args.final_runs < 1:
        raise sw.SpecError("--final-runs: wants an integer >= 1")
    vseeds = args.validation_seeds
    if vseeds is not None:
        vseeds = check_validation_seeds(list(dict.fromkeys(vseeds)), spec["seeds"], seeds,
                                        "--validation-seeds")
    finals, vrows = pick_and_report(spec, out, args, top_distinct(cands, args.top), vseeds,
                                    seeds, args.final_runs)
    cost = dict(evaluations=len(rows) * len(spec["seeds"]),
                env_steps=sum(int(r["env_steps"]) for r in rows),
                training_wall_s_sum_of_runs=round(sum(float(r["wall_s"]) for r in rows), 1))
    def stage_cost(rows, n):
        return dict(evaluations=sum(n for f in rows if f["status"] == "ok"),
                    env_steps=sum(int(f.get("env_steps", 0) or 0) for f in rows),
                    training_wall_s_sum_of_runs=round(sum(float(f.get("wall_s", 0) or 0)
                                                          for f in rows), 1),
                    cpu_s=round(sum(float(f.get("cpu_s", 0) or 0) for f in rows), 1))
    summary = dict(search_cost=cost, final_cost=stage_cost(finals, len(seeds)),
                   final_seeds=seeds, final=finals)
    if vseeds:
        summary.update(validation_seeds=vseeds,
                       validation_cost=stage_cost(vrows, len(vseeds)))
    drl_cli.write_text(out / "final.json", json.dumps(summary, indent=1) + "\n")
    bad = [f for f in finals if f["status"] != "ok"]
    for f in finals:
        if f["status"] == "ok":
            v = (f"validation {float(f['validation_score']):.2f}, "
                 if f.get("validation_status") == "ok" else "")
            print(f"drl-sweep: final {sw.point_name({n: f[n] for n in names})}: search "
                  f"{f['search_score']:.2f}, {v}fresh seeds {f['fresh_seeds']}: "
                  f"{f['fresh_final_index']:.2f} +- {f['fresh_final_index_se']:.2f} "
                  f"(IQM {f['fresh_iqm']:.2f} [{f['fresh_iqm_ci95'][0]:.2f}, "
                  f"{f['fresh_iqm_ci95'][1]:.2f}])")
    return 1 if bad else 0


def _number(text):
    try:
        v = float(text)
    except ValueError:
        return text
    return int(v) if v.is_integer() and "." not in text and "e" not in text.lower() else v
