"""Trajectory pictures of a drl-hil run: reads drl.sim_pose_t (DRL_SIM_POSE) from the run's
LCM log and draws, per scheme, one panel per start pose with every trial's robot path (line),
ball path (dotted) and end (o goal, x otherwise), on the field of sim/field.h.

    drl-hil-plot --log results/hil/hil.lcmlog --out results/hil [--build build]

The generated message types are looked up in --build (default $DRL_BUILD, else build/ beside
tools/). Writes OUT/traj-<scheme>.png; a missing OUT is created (and said so).
"""

import argparse
import sys
from collections import defaultdict
from pathlib import Path

from decrl import logs as drl_logs
from decrl.field import draw_field
from decrl.logs import LogError
from decrl import cli as drl_cli

PHASE_HIDDEN, PHASE_GOAL = 0, 2


def read_poses(log):
    drl = drl_logs.import_types()
    runs = defaultdict(lambda: defaultdict(list))  # tag -> (pose, trial) -> [msg]
    for _, _, data in drl_logs.events(str(log), {drl_logs.constants().DRL_CHANNEL_SIM_POSE}):
        try:
            m = drl.sim_pose_t.decode(data)
        except ValueError:
            continue
        if m.phase == PHASE_HIDDEN or m.trial < 0:
            continue
        runs[m.tag][(m.start_pose, m.trial)].append(m)
    return runs


@drl_cli.command("drl-hil-plot")
def main(argv=None):
    ap = argparse.ArgumentParser(prog="drl-hil-plot", description=__doc__.split("\n\n")[0])
    ap.add_argument("--log", required=True, help="drl-hil's LCM log (OUT/hil.lcmlog)")
    ap.add_argument("--build", help="build tree with lcmtypes/python (default $DRL_BUILD or "
                    "build/ beside tools/)")
    ap.add_argument("--out", required=True, help="folder for traj-<scheme>.png")
    a = ap.parse_args(argv)
    if a.build:
        import os
        os.environ["DRL_BUILD"] = a.build
    try:
        runs = read_poses(a.log)
        if not runs:
            raise LogError(f"{a.log}: no DRL_SIM_POSE messages of a trial")
        out = drl_cli.make_dir("drl-hil-plot", "--out", a.out)
    except (LogError, OSError) as ex:
        print(f"drl-hil-plot: {ex}", file=sys.stderr)
        return 1
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    for tag, trials in runs.items():
        poses = sorted({p for p, _ in trials})
        n = len(poses)
        cols = min(n, 4)
        rows = (n + cols - 1) // cols
        fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.4 * rows), squeeze=False)
        for ax in axes.flat[n:]:
            ax.axis("off")
        for ax, pose in zip(axes.flat, poses):
            draw_field(ax)
            ax.tick_params(labelsize=6)
            goals = total = 0
            for (p, trial), ms in sorted(trials.items()):
                if p != pose:
                    continue
                total += 1
                end = ms[-1]
                goal = end.phase == PHASE_GOAL
                goals += goal
                c = "tab:green" if goal else "tab:red"
                ax.plot([m.robot_x for m in ms], [m.robot_y for m in ms], lw=0.8, color=c, alpha=0.7)
                ax.plot([m.ball_x for m in ms], [m.ball_y for m in ms], lw=0.8, ls=":", color="tab:orange")
                ax.plot(ms[0].robot_x, ms[0].robot_y, "s", ms=3, color="k")
                ax.plot(end.ball_x, end.ball_y, "o" if goal else "x", ms=4, color=c)
            ax.set_title(f"{tag} pose {pose}: {goals}/{total} goals", fontsize=8)
        fig.tight_layout()
        path = out / f"traj-{tag}.png"
        drl_cli.savefig(fig, path, dpi=120)
        plt.close(fig)
        print(f"drl-hil-plot: wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
