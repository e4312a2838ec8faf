"""drl-states: the states a greedy policy decided on, from drl-eval logs, as a text file.

    drl-states EVAL.lcmlog [EVAL.lcmlog ...] -o states.txt [--policy K]

Writes one line per decision (the observed state of every non-terminal step of every episode in
DRL_EVAL_STEP, the learners' state units, space-separated), the input of
`drl-export --states` (fixed-point vs float agreement) and `drl-flash --bench-states`
(cycles per decision on the robot). --policy keeps the steps of drl-eval's policy K only
(by default all evaluated policies; -1 is the random baseline).
"""
from __future__ import annotations


import argparse
import sys
from pathlib import Path

from decrl import logs as drl_logs
from decrl.logs import LogError
from decrl import cli as drl_cli


def decision_states(path, policy=None):
    """(problem, observed states of the non-terminal steps in log order)."""
    drl = drl_logs.import_types()
    out, problems, policies = [], set(), set()
    for _, _, data in drl_logs.events(path, {drl_logs.constants().DRL_CHANNEL_EVAL_STEP}):
        try:
            m = drl.eval_step_t.decode(data)
        except ValueError as ex:
            raise LogError(f"{path}: an evaluation step does not decode ({ex})") from ex
        policies.add(m.policy)
        if m.terminal or (policy is not None and m.policy != policy):
            continue
        problems.add(m.problem)
        out.append(list(m.state))
    if not out and policy is not None and policies and policy not in policies:
        raise LogError(f"{path}: holds no steps of policy {policy}; its evaluations are of "
                       f"policy {', '.join(map(str, sorted(policies)))} (-1: the random "
                       "baseline)")
    if not out:
        raise LogError(f"{path}: holds no non-terminal evaluation steps (channel DRL_EVAL_STEP)")
    if len(problems) > 1:
        raise LogError(f"{path}: mixes problems ({', '.join(sorted(problems))})")
    return problems.pop(), out


@drl_cli.command("drl-states")
def main(argv=None):
    ap = argparse.ArgumentParser(prog="drl-states", description=__doc__.split("\n")[0])
    ap.add_argument("logs", nargs="+", help="drl-eval LCM logs")
    ap.add_argument("-o", "--out", required=True, help="text file to write")
    ap.add_argument("--policy", type=drl_cli.int_in(-1), default=None,
                    help="only drl-eval's policy K (-1: the random baseline)")
    args = ap.parse_args(argv)
    drl_cli.refuse_inputs_as_outputs({"--out": args.out}, args.logs)
    try:
        per_log = [decision_states(p, args.policy) for p in args.logs]
    except LogError as ex:
        print(f"drl-states: {ex}", file=sys.stderr)
        return 1
    problems = sorted({prob for prob, _ in per_log})
    if len(problems) > 1:
        print(f"drl-states: the logs are of different problems ({', '.join(problems)}); one "
              "states file is for one policy's problem", file=sys.stderr)
        return 1
    states = [s for _, ss in per_log for s in ss]
    n = {len(s) for s in states}
    if len(n) != 1:
        print(f"drl-states: states of different sizes {sorted(n)}", file=sys.stderr)
        return 1
    try:
        drl_cli.output_file("drl-states", "--out", args.out)
    except OSError as ex:
        print(f"drl-states: {ex}", file=sys.stderr)
        return 1
    with drl_cli.atomic(args.out) as f:
        for s in states:
            f.write(" ".join(f"{v:.9g}" for v in s) + "\n")
    print(f"drl-states: {len(states)} states of {n.pop()} dimensions -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
