"""Ball-pushing results of two presets side by side (Table 3's simulated column).

Reads what tools/reproduce_ballpush.sh leaves in each experiment folder: the training summaries
(<scheme>.summary.txt, printed by drl-train) and the evaluation summaries (eval-<scheme>.txt and
eval-random-<scheme>.txt, printed by drl-eval), and prints a markdown table with one column per
preset and the paper's values, then one sentence per number saying which preset is closer.

Usage: drl-presets --paper results/ballpush --other results/ballpush-authors
           [--name authors]
"""
import argparse
import re
import sys
from pathlib import Path

from decrl import labels
from decrl import cli as drl_cli

# Leottau et al. 2016, Table 3 and section 4.2: best-policy success in simulation, and the
# episode at which DRL's cumulative % of goals first reaches 37.98 (CRL: "more than twice").
PAPER = {s: {"best": labels.PAPER["ballpush"][s]["final"], "tth": labels.PAPER["ballpush"][s]["ttt"]}
         for s in ("drl", "crl")}

BEST_RE = re.compile(r"(\d+)/(\d+) greedy episodes scored = ([0-9.]+) %")
TTH_RE = re.compile(r"time to threshold [0-9.]+: (?:episode )?(\d+|not reached)")
FINAL_RE = re.compile(r"final performance \(mean of the last \d+ episodes\): (-?[0-9.]+)")


def read_text(path):
    try:
        return Path(path).read_text()
    except OSError as e:
        sys.exit(f"drl-presets: cannot read {path}: {e.strerror} "
                 "(run tools/reproduce_ballpush.sh for that preset first)")


def results(folder):
    """Per scheme: best-policy %, its goal count and episodes, random %, time to threshold."""
    out = {}
    for scheme in ("drl", "crl"):
        ev = BEST_RE.search(read_text(Path(folder) / f"eval-{scheme}.txt"))
        rnd = BEST_RE.search(read_text(Path(folder) / f"eval-random-{scheme}.txt"))
        train = read_text(Path(folder) / f"{scheme}.summary.txt")
        tth = TTH_RE.search(train)
        final = FINAL_RE.search(train)
        if not (ev and rnd and tth and final):
            sys.exit(f"drl-presets: {folder}: a summary of {scheme} is not in the expected "
                     "form (drl-train / drl-eval output)")
        out[scheme] = {
            "best": float(ev.group(3)), "goals": int(ev.group(1)), "n": int(ev.group(2)),
            "random": float(rnd.group(3)),
            "tth": None if tth.group(1) == "not reached" else int(tth.group(1)),
            "final": float(final.group(1)),
        }
    return out


def fmt_tth(v):
    return "not reached" if v is None else str(v)


def closer(a, b, ref):
    """Which of a, b is nearer ref ('first', 'second', or 'equal')."""
    if a is None or b is None or ref is None:
        return None
    da, db = abs(a - ref), abs(b - ref)
    return "equal" if da == db else ("first" if da < db else "second")


@drl_cli.command("drl-presets")
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--paper", required=True, help="experiment folder of the paper preset")
    ap.add_argument("--other", required=True, help="experiment folder of the other preset")
    ap.add_argument("--name", default="authors", help="the other preset's name (default authors)")
    a = ap.parse_args(argv)
    p, o = results(a.paper), results(a.other)
    rows = [
        ("best policy, % goals over greedy episodes", "best", lambda v: f"{v:.2f}"),
        ("random policy, % goals", "random", lambda v: f"{v:.2f}"),
        ("% goals at episode 1000 (training)", "final", lambda v: f"{v:.2f}"),
        ("first episode >= 37.98 % goals", "tth", fmt_tth),
    ]
    print(f"\n## Presets side by side: paper (the paper's text) and {a.name} (the authors' code)\n")
    print(f"| scheme | measure | preset paper | preset {a.name} | paper |")
    print("|---|---|---|---|---|")
    for scheme in ("drl", "crl"):
        for label, key, f in rows:
            ref = PAPER[scheme].get(key)
            print(f"| {scheme.upper()} | {label} | {f(p[scheme][key])} | {f(o[scheme][key])} | "
                  f"{'' if ref is None else ref} |")
    print()
    for scheme in ("drl", "crl"):
        for label, key, f in rows:
            ref = PAPER[scheme].get(key)
            c = closer(p[scheme][key], o[scheme][key], ref)
            if c is None:
                continue
            who = {"first": "the paper preset", "second": f"the {a.name} preset",
                   "equal": "both presets equally"}[c]
            print(f"- {scheme.upper()}, {label}: {who} closer to the paper's {ref} "
                  f"(paper preset {f(p[scheme][key])}, {a.name} {f(o[scheme][key])}).")
    if a.name == "authors":
        print("- What moves: the authors' preset changes the world (an 800 mm square field, so "
              "the robot starts at most 0.45 m behind the ball instead of 0.6 m, and a 60 mm/s "
              "speed cap instead of 100 mm/s) and the learning (5 DRL v_l actions instead of 7, "
              "a softmax schedule 3x steeper, a zeroed first update per episode) at once. Both "
              "schemes gain alike, which points at the world (a shorter approach is easier "
              "for any learner) more than at the learning conventions, but this experiment does "
              "not separate them: that needs one 25-run experiment per convention.")
    order_p = p["drl"]["best"] > p["crl"]["best"]
    order_o = o["drl"]["best"] > o["crl"]["best"]
    print(f"- The paper's order (best DRL policy above best CRL policy) holds with the paper "
          f"preset: {'yes' if order_p else 'no'}; with the {a.name} preset: "
          f"{'yes' if order_o else 'no'}.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
