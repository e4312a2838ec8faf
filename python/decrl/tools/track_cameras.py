"""drl-track-cameras: the tracker calibrated as a user would, over many synthetic cameras.

    drl-track-cameras [--out DIR] [--frames N] [--only NAME ...] [--list]

For each camera setting below (lens, height, tilt, light, shadow, compression, motion blur,
patch colours), drl-camera renders one still frame with the robot and the ball standing on the
field, a video of the drive script and a video of random poses (some with the robot out of
view), each with its true scene. drl-track then does what a lab does with one still frame and no
hand-edited file: --calibrate --sample-colours (self-calibrating the lens: no intrinsics), and
tracks both videos into CSV. The tracked poses are compared with the truth:

  robot position p95 / worst (mm), heading p95 / worst (deg), ball p95 / worst (mm), the share
  of frames with the robot in view reported seen, and frames reported seen with the robot out
  of view (should be 0).

With --tape the calibration is also given the camera's height (--camera-height), as a user who
measured it with a tape would: from one still frame of a camera that looks nearly straight down,
height and focal length trade, and the robot's marker 75 mm up is placed through that height.
--tape-off M gives that height M metres off (a tape read 5 cm short: --tape-off -0.05).
--intrinsics gives the camera's true intrinsics (drl-camera --intrinsics-out), as a chessboard
calibration would, so that only the pose comes from the still.

Writes DIR/cameras.md and DIR/cameras.json (default DIR: a temporary folder, removed after;
give --out to keep the frames, configs and CSVs). Exit status 1 if a calibration fails (the
table says which and why) or a program fails.
The settings are not the ones the tracker was developed on alone: add yours to CAMERAS.
"""
from __future__ import annotations


import argparse
import csv
import json
import math
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from decrl import cli as drl_cli

# name -> drl-camera options (each also gets the video's own MJPG compression)
CAMERAS = {
    "default": "",
    "lab": "--k1 -0.1 --k2 0.01 --focal 560 --shadow 0.45 --shadow-at 0.35,0.45 "
           "--front-bgr 30,200,230 --back-bgr 210,140,0 --exposure 0.016",
    "wide-low": "--height 1.5 --focal 420 --k1 -0.2 --k2 0.04 --tilt 4 --exposure 0.01",
    "high": "--height 3.2 --focal 900 --tilt 1 --yaw -3",
    "tilted": "--height 2.2 --focal 520 --tilt 8 --yaw 20 --k1 -0.08",
    "dim": "--gradient 0.8 --vignette 0.35 --shadow 0.6 --shadow-radius 120 --noise 6",
    "tangential": "--focal 520 --k1 -0.12 --p1 0.004 --p2 -0.003 --tilt 5",
    "colours": "--front-bgr 0,210,120 --back-bgr 200,60,160 --ball-bgr 40,140,255 --focal 600",
    "sensor": "--supersample 4 --blur 1.0 --k1 -0.1 --focal 560 --exposure 0.02",
    "far": "--height 3.0 --focal 420 --k1 -0.1 --exposure 0.02 --shadow 0.4",
    "vertical-wide": "--height 2.0 --focal 580 --k1 -0.25 --k2 0.06 --tilt 1 --yaw 2 "
                     "--shadow 0.45 --shadow-at 0.35,0.45 --front-bgr 30,200,230 "
                     "--back-bgr 210,140,0 --exposure 0.016",
    "lab-offset": "--k1 -0.1 --k2 0.01 --focal 560 --principal 331,232 --shadow 0.45 "
                  "--shadow-at 0.35,0.45 --front-bgr 30,200,230 --back-bgr 210,140,0 "
                  "--exposure 0.016",
    "vertical-offset": "--height 2.1 --focal 570 --k1 -0.22 --k2 0.05 --tilt 0.5 --yaw -2 "
                       "--principal 331,233 --shadow 0.45 --shadow-at 0.35,0.45 "
                       "--front-bgr 30,200,230 --back-bgr 210,140,0 --exposure 0.016",
}


def run(cmd, **kw):
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, **kw)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def compare(truth, tracked):
    """Errors of the tracked frames against the truth (same frame order)."""
    if len(truth) != len(tracked):
        raise RuntimeError(f"{len(tracked)} tracked frames against {len(truth)} true ones")
    pos, head, ball = [], [], []
    in_view = seen_in_view = false_seen = ball_in = ball_seen = 0
    for t, k in zip(truth, tracked):
        present, seen = t["robot_present"] == "1", k["robot_seen"] == "1"
        if present:
            in_view += 1
            if seen:
                seen_in_view += 1
                pos.append(math.hypot(float(k["robot_x"]) - float(t["robot_x"]),
                                      float(k["robot_y"]) - float(t["robot_y"])) * 1000)
                head.append(abs(math.degrees(wrap(float(k["robot_theta"])
                                                  - float(t["robot_theta"])))))
        elif seen:
            false_seen += 1
        if t["ball_present"] == "1":
            ball_in += 1
            if k["ball_seen"] == "1":
                ball_seen += 1
                ball.append(math.hypot(float(k["ball_x"]) - float(t["ball_x"]),
                                       float(k["ball_y"]) - float(t["ball_y"])) * 1000)

    res = dict(frames=len(truth), robot_in_view=in_view, robot_seen_in_view=seen_in_view,
               robot_seen_out_of_view=false_seen, ball_in_view=ball_in, ball_seen=ball_seen)
    for name, v in (("robot", pos), ("heading", head), ("ball", ball)):
        unit = "deg" if name == "heading" else "mm"
        res[f"{name}_p95_{unit}"] = round(float(np.percentile(v, 95)), 2) if v else None
        res[f"{name}_worst_{unit}"] = round(max(v), 2) if v else None
    return res


def true_height(opts):
    o = opts.split()
    return float(o[o.index("--height") + 1]) if "--height" in o else 2.0  # drl-camera's default


def one(name, opts, d, binp, frames, tape, tangential, intrinsics=False):
    cam, track = binp / "drl-camera", binp / "drl-track"
    o = opts.split()
    res = dict(camera=name, options=opts)
    r = run([cam, "--script", "still", "--frames", 1, "--png", d / "still.png",
             "--mjpg-quality", 80, "--intrinsics-out", d / "intrinsics.yml", *o])
    if r.returncode:
        raise RuntimeError(f"drl-camera still: {r.stderr.strip()}")
    cal = [track, "--calibrate", d / "cal.yml", "--image", d / "still.png", "--sample-colours"]
    if tape is not None:
        cal += ["--camera-height", f"{true_height(opts) + tape:.4f}"]
    if intrinsics:
        cal += ["--intrinsics", d / "intrinsics.yml"]
    if tangential:
        cal += ["--tangential"]
    r = run(cal)
    drl_cli.write_text(d / "calibrate.txt", r.stdout + r.stderr)
    if r.returncode:
        res["calibration"] = "failed: " + (r.stderr.strip().splitlines() or ["?"])[-1]
        return res
    res["calibration"] = "ok"
    res["height_found_m"] = calibrated_height(r.stderr)
    rows = {}
    for script, n in (("drive", frames), ("random", frames)):
        video, truth, out = d / f"{script}.avi", d / f"{script}-truth.csv", d / f"{script}.csv"
        r = run([cam, "--script", script, "--frames", n, "--seed", 7, "--out", video,
                 "--truth", truth, *o])
        if r.returncode:
            raise RuntimeError(f"drl-camera {script}: {r.stderr.strip()}")
        r = run([track, "--config", d / "cal.yml", "--video", video, "--no-publish", "--quiet",
                 "--csv", out])
        if r.returncode:
            raise RuntimeError(f"drl-track {script}: {r.stderr.strip()}")
        rows[script] = compare(read_csv(truth), read_csv(out))
    res.update(rows)
    return res


def calibrated_height(report):
    """The camera height drl-track --calibrate reports ("camera at (x, y, z) m"), m; None if
    the report has none."""
    m = re.search(r"camera at \(([-+\d.]+), ([-+\d.]+), ([-+\d.]+)\) m", report)
    return float(m.group(3)) if m else None


def table(results):
    head = ("| camera | height found (m) | video | robot p95 / worst (mm) | "
            "heading p95 / worst (deg) | ball p95 / worst (mm) | robot seen in view | "
            "seen out of view |")
    lines = [head, "|" + "---|" * 8]
    for r in results:
        if r["calibration"] != "ok":
            lines.append(f"| {r['camera']} | | calibration {r['calibration']} | | | | | |")
            continue
        for s in ("drive", "random"):
            e = r[s]
            lines.append(
                f"| {r['camera']} | {r['height_found_m']} | {s} | {e['robot_p95_mm']} / {e['robot_worst_mm']} | "
                f"{e['heading_p95_deg']} / {e['heading_worst_deg']} | {e['ball_p95_mm']} / "
                f"{e['ball_worst_mm']} | {e['robot_seen_in_view']} of {e['robot_in_view']} | "
                f"{e['robot_seen_out_of_view']} of {e['frames'] - e['robot_in_view']} |")
    return "\n".join(lines) + "\n"


@drl_cli.command("drl-track-cameras")
def main(argv=None):
    ap = argparse.ArgumentParser(prog="drl-track-cameras", description=__doc__.split("\n")[0],
                                 epilog="Settings: " + ", ".join(CAMERAS))
    ap.add_argument("--out", help="keep everything in this folder (default: a temporary one)")
    ap.add_argument("--frames", type=drl_cli.int_in(10, 100000), default=150,
                    help="frames per video (default 150)")
    ap.add_argument("--only", nargs="+", metavar="NAME", help="only these settings")
    ap.add_argument("--tape", action="store_true",
                    help="give --calibrate the true camera height (--camera-height), as if "
                    "measured with a tape")
    ap.add_argument("--tape-off", type=drl_cli.float_in(-1.0, 1.0), default=None, metavar="M",
                    help="with --tape: give the height M metres off the true one (e.g. -0.05)")
    ap.add_argument("--intrinsics", action="store_true",
                    help="give --calibrate the camera's true intrinsics (--intrinsics)")
    ap.add_argument("--tangential", action="store_true",
                    help="self-calibrate p1, p2 too (drl-track --calibrate --tangential)")
    ap.add_argument("--list", action="store_true", help="print the settings and exit")
    args = ap.parse_args(argv)
    if args.list:
        for k, v in CAMERAS.items():
            print(f"{k}: {v or '(renderer defaults)'}")
        return 0
    if args.tape_off is not None and not args.tape:
        ap.error("--tape-off needs --tape (it shifts the height --tape gives)")
    if args.tape and args.intrinsics:
        ap.error("--tape and --intrinsics: with intrinsics the height comes from the still")
    names = args.only or list(CAMERAS)
    for n in names:
        if n not in CAMERAS:
            ap.error(f"--only {n}: no such setting (have: {', '.join(CAMERAS)})")
    binp = drl_cli.build_dir() / "bin"
    for p in ("drl-camera", "drl-track"):
        if not (binp / p).exists():
            print(f"drl-track-cameras: {binp / p} not built (make build)", file=sys.stderr)
            return 1
    tmp = None
    if args.out:
        out = drl_cli.make_dir("drl-track-cameras", "--out", args.out)
    else:
        tmp = tempfile.TemporaryDirectory(prefix="track-cameras-")
        out = Path(tmp.name)
    results, failed = [], 0
    for i, n in enumerate(names):
        d = out / n
        d.mkdir(parents=True, exist_ok=True)
        print(f"drl-track-cameras: [{i + 1}/{len(names)}] {n}", file=sys.stderr, flush=True)
        try:
            tape = (args.tape_off or 0.0) if args.tape else None
            r = one(n, CAMERAS[n], d, binp, args.frames, tape, args.tangential,
                    args.intrinsics)
        except RuntimeError as ex:
            print(f"drl-track-cameras: {n}: {ex}", file=sys.stderr)
            return 1
        failed += r["calibration"] != "ok"
        results.append(r)
    md = table(results)
    print(md, end="")
    if args.out:
        drl_cli.write_text(out / "cameras.md",
            "# drl-track over synthetic cameras, self-calibrated from one still frame"
            + (" and the camera's height" if args.tape else "")
            + (", p1 and p2 fitted" if args.tangential else "") + "\n\n" + md)
        drl_cli.write_text(out / "cameras.json", json.dumps(results, indent=1) + "\n")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
