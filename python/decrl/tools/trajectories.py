"""drl-trajectories: draw evaluated ball-pushing episodes on the field.

    drl-trajectories EVAL.lcmlog [EVAL.lcmlog ...] --png trajectories.png [--episodes 6]

Reads drl-eval's per-step poses (DRL_EVAL_STEP) and draws, for the first few episodes of each
log, the robot's path with its heading every few steps, the ball's path, and the goal, on the
whole field (metres; origin at the field centre, goal at x = +0.75), with the ball's end marked
as a goal (star) or a miss (cross). drl-eval seeds each episode on its own, so logs evaluated
with the same --seed show the same start poses side by side. PNG at 200 dpi and a PDF.
"""
from __future__ import annotations


import argparse
import sys
from pathlib import Path

import numpy as np

from decrl import logs as drl_logs
from decrl.field import draw_field
from decrl.logs import LogError
from decrl import cli as drl_cli

# The problems whose evaluation steps carry poses on the field.
FIELD_PROBLEMS = {"ballpush", "dribbling"}

@drl_cli.command("drl-trajectories")
def main(argv=None):
    ap = argparse.ArgumentParser(prog="drl-trajectories", description=__doc__.split("\n")[0])
    ap.add_argument("logs", nargs="+", help="drl-eval LCM logs")
    ap.add_argument("--png", required=True, help="figure to write")
    ap.add_argument("--episodes", type=drl_cli.int_in(1, 1000), default=6,
                    help="episodes per log, 1..1000 (default 6)")
    ap.add_argument("--field", nargs=2, type=drl_cli.float_in(0.1, 20.0),
                    metavar=("LENGTH", "WIDTH"),
                    help="field size in m, the goal in the middle of the short side at x = "
                    "+LENGTH/2 (default: sim/field.h's, 1.5 x 1; the ball-pushing preset "
                    "'authors' has 0.8 x 0.8)")
    args = ap.parse_args(argv)
    drl_cli.refuse_inputs_as_outputs(
        {"--png": args.png, "--png (its PDF)": str(Path(args.png).with_suffix(".pdf"))}, args.logs)
    try:
        per_log = [drl_logs.load_trajectories(p, args.episodes) for p in args.logs]
        for p, eps in zip(args.logs, per_log):
            probs = sorted({t["problem"] for t in eps.values()} - FIELD_PROBLEMS)
            if probs:
                raise LogError(f"{p}: an evaluation of {', '.join(probs)}, which has no field "
                               "to draw (trajectories are of ballpush and dribbling)")
        field = args.field or (None, None)
        drl_cli.output_file("drl-trajectories", "--png", args.png)
    except (LogError, OSError) as ex:
        print(f"drl-trajectories: {ex}", file=sys.stderr)
        return 1
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(per_log), figsize=(6.5 * len(per_log), 5.2), squeeze=False)
    colours = plt.cm.tab10(np.linspace(0, 1, 10))
    for ax, eps, path in zip(axes[0], per_log, args.logs):
        draw_field(ax, *field)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        scored = 0
        for k, (e, t) in enumerate(eps.items()):
            c = colours[k % 10]
            r, b = t["robot"], t["ball"]
            ax.plot(r[:, 0], r[:, 1], "-", color=c, lw=1.2)
            every = max(1, len(r) // 8)
            ax.quiver(r[::every, 0], r[::every, 1], np.cos(r[::every, 2]), np.sin(r[::every, 2]),
                      color=c, scale=25, width=0.004)
            ax.plot(b[:, 0], b[:, 1], ":", color=c, lw=1.5)
            ax.plot(r[0, 0], r[0, 1], "s", color=c, ms=6)
            if t["goal"]:
                ax.plot(b[-1, 0], b[-1, 1], "*", color="orange", mec=c, ms=13)
            else:
                ax.plot(b[-1, 0], b[-1, 1], "X", color="red", mec=c, ms=9)
            scored += t["goal"]
            # Episodes that start further left (dribbling) widen the view.
            ax.set_xlim(min(ax.get_xlim()[0], float(r[:, 0].min()) - 0.05), ax.get_xlim()[1])
        scheme = next(iter(eps.values()))["scheme"]
        ax.set_title(f"{scheme.upper()}: {len(eps)} greedy episodes, {scored} scored", fontsize=10)
        ax.grid(alpha=0.2)
        from matplotlib.lines import Line2D
        handles = [Line2D([], [], color="gold", lw=5, label="goal"),
                   Line2D([], [], color="grey", marker="s", ls="-", label="robot start, path"),
                   Line2D([], [], color="grey", ls=":", label="ball path"),
                   Line2D([], [], color="orange", marker="*", ms=12, ls="none",
                          label="ball's end: goal"),
                   Line2D([], [], color="red", marker="X", ms=8, ls="none",
                          label="ball's end: miss")]
        ax.legend(handles=handles, loc="lower left", fontsize=7)
    fig.tight_layout()
    drl_cli.savefig(fig, args.png, dpi=200)
    drl_cli.savefig(fig, Path(args.png).with_suffix(".pdf"))
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
