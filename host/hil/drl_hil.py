#!@DRL_PYTHON@
"""drl-hil: the hardware-in-the-loop run of the ball-pushing policies (paper Table 3, "real").

Starts, for each scheme, the firmware (drl-avrsim with the real AVR image if there is one, else
drl-robot-emu), uploads the policy (drl-flash, onboard mode), then drl-track, drl-link and
drl-field as separate processes that talk LCM over udpm:// inside a private network namespace
made here (unshare --net; loopback up, multicast on, 224.0.0.0/4 routed to lo), so no packet
leaves the machine. lcm-logger records every channel but the camera frames.

Wheel commands reach the simulated field through the firmware's stdout: both drl-robot-emu and
drl-avrsim print "wheels L R t=MS" for each change of the wheel command (MiaBot units), and that
pipe is drl-field's stdin.

Outputs in --out (default results/hil): hil.lcmlog (lcm-logger), trials-<scheme>.csv (one line
per trial, from drl-field), table3-real.md (% goals per scheme), traj-<scheme>.png (trajectory
pictures, drl-hil-plot), logs/ (each process's stderr).

Every run is bounded: --poses x --trials trials per scheme, --trial-s simulated seconds per
trial, and a wall-clock limit per scheme derived from them (or --max-wall-s).
Exit status: 0 ok, 1 run-time error, 2 usage error, 77 no network namespace possible (skip).
"""
import argparse
import csv
import ctypes
import os
import shutil
import shlex
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CONFIGURED_ROOT = "@PROJECT_SOURCE_DIR@"  # filled in by CMake in the build tree's copy
URL = "udpm://239.255.76.67:7667?ttl=0"
PAPER_REAL = {"drl": 68.57, "crl": 57.14}
NETNS_ENV = "DRL_HIL_IN_NETNS"
NPOSES = 7  # host/hil/start_poses.h, HIL_NPOSES

# The package's shared command-line helpers (strict numbers, the output-folder rule).
from decrl import cli as drl_cli  # noqa: E402


def pose_list(s):
    """argparse type: start poses as "0-6" or "0,2,5-6", each in 0..NPOSES-1."""
    out = []
    try:
        for part in s.split(","):
            lo, dash, hi = part.partition("-")
            a, b = int(lo, 10), int(hi, 10) if dash else int(lo, 10)
            if not (0 <= a <= b < NPOSES):
                raise ValueError
            out += range(a, b + 1)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{s!r}: wants poses in 0..{NPOSES - 1} as N, N-M or a comma list (e.g. 0-6)") from None
    return out


def die(msg, code=1):
    print(f"drl-hil: {msg}", file=sys.stderr)
    sys.exit(code)


def find_root(args):
    if args.root:
        return Path(args.root).resolve()
    if not CONFIGURED_ROOT.startswith("@"):
        return Path(CONFIGURED_ROOT)
    here = Path(__file__).resolve()
    for p in [here.parent, *here.parents]:
        if (p / "config" / "track-sim.yml").exists() and (p / "tools").is_dir():
            return p
    return Path.cwd()


def enter_netns(argv):
    """Re-executes this script inside a new network namespace (root, or a user namespace)."""
    if os.environ.get(NETNS_ENV) == "1":
        return
    unshare = shutil.which("unshare")
    if not unshare:
        die("unshare (util-linux) not found: cannot make a private network namespace", 77)
    for extra in ([], ["--map-root-user"]):
        probe = subprocess.run([unshare, "--net", *extra, "true"], capture_output=True)
        if probe.returncode == 0:
            env = dict(os.environ, **{NETNS_ENV: "1"})
            cmd = [unshare, "--net", *extra, sys.executable, os.path.abspath(__file__), *argv]
            os.execve(unshare, cmd, env)
    die("unshare --net is not permitted here (needs root or user namespaces): "
        + probe.stderr.decode(errors="replace").strip(), 77)


def setup_loopback():
    for cmd in (["ip", "link", "set", "lo", "up"], ["ip", "link", "set", "lo", "multicast", "on"],
                ["ip", "route", "add", "224.0.0.0/4", "dev", "lo"]):
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0 and "File exists" not in r.stderr:
            die(f"{' '.join(cmd)}: {r.stderr.strip()}")


try:
    _LIBC = ctypes.CDLL(None, use_errno=True)  # prctl, in the children
except OSError:
    _LIBC = None
STOP_GRACE_S = 1.0  # a helper that has not ended this long after SIGTERM gets SIGKILL
END_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def _child_setup():
    """Runs in each child between fork and exec: the end signals unblocked (the parent blocks
    them around the fork) and SIGTERM when drl-hil itself dies, even by SIGKILL, so no helper
    outlives the run."""
    signal.pthread_sigmask(signal.SIG_UNBLOCK, END_SIGNALS)
    if _LIBC is not None:
        _LIBC.prctl(1, int(signal.SIGTERM), 0, 0, 0)  # PR_SET_PDEATHSIG
    if os.getppid() == 1:  # the parent died before prctl took effect
        os._exit(1)


class Procs:
    """Helpers started by this run (and their pids, in logs/pids.txt). Each is stopped by its
    pid, in reverse order: SIGTERM, and SIGKILL if it has not ended STOP_GRACE_S later; every
    one is waited for. The end signals are blocked while a child starts, so an interrupt
    cannot fall between the fork and the bookkeeping and leave a helper nobody knows of."""

    def __init__(self, logdir):
        self.logdir = logdir
        self.items = []

    def start(self, name, cmd, **kw):
        err = open(self.logdir / f"{name}.err", "w")
        kw.setdefault("stdout", subprocess.DEVNULL)
        old = signal.pthread_sigmask(signal.SIG_BLOCK, END_SIGNALS)
        try:
            p = subprocess.Popen([str(c) for c in cmd], stderr=err, preexec_fn=_child_setup,
                                 **kw)
            self.items.append((name, p, err))
            with open(self.logdir / "pids.txt", "a") as f:
                f.write(f"{p.pid} {name}\n")
            with open(self.logdir / "commands.txt", "a") as f:  # what exactly ran
                f.write(f"{name}: {shlex.join(str(c) for c in cmd)}\n")
        finally:
            signal.pthread_sigmask(signal.SIG_SETMASK, old)
        return p

    def run(self, name, cmd, timeout, **kw):
        """Starts a helper, waits for it (at most timeout s, then stops it) and returns
        (returncode, its stderr); its stdout goes to logs/NAME.out."""
        with open(self.logdir / f"{name}.out", "w") as out:
            p = self.start(name, cmd, stdout=out, **kw)
            try:
                p.wait(timeout)
            except subprocess.TimeoutExpired:
                print(f"drl-hil: {name} over its {timeout:g} s, stopping it", file=sys.stderr)
            finally:
                self.stop(p)
                self.items = [it for it in self.items if it[1] is not p]
        err = (self.logdir / f"{name}.err").read_text(errors="replace")
        out = (self.logdir / f"{name}.out").read_text(errors="replace")
        return p.returncode, out, err

    @staticmethod
    def stop(p):
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
            try:
                p.wait(STOP_GRACE_S)
            except subprocess.TimeoutExpired:
                p.kill()
        p.wait()

    def stop_all(self):
        while self.items:
            name, p, err = self.items.pop()
            self.stop(p)
            err.close()


def wait_path(path, proc, timeout):
    t = time.monotonic() + timeout
    while time.monotonic() < t:
        if os.path.exists(path):
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.05)
    return False


def prepare_policy(bin_dir, src, work, name, mode, procs):
    """Onboard needs a .pol (drl-export from a .qtab); host mode takes either."""
    src = Path(src)
    if not src.exists():
        die(f"policy {src} not found")
    if mode == "host" or src.suffix == ".pol":
        return src
    out = work / f"{name}.pol"
    rc, sout, serr = procs.run(f"export-{name}", [bin_dir / "drl-export", src, out], 120)
    if rc != 0:
        die(f"drl-export {src}: {serr.strip() or sout.strip()}")
    return out


def run_scheme(a, bin_dir, root, name, policy, out, procs, work):
    robot = work / f"robot-{name}"
    fw_kind = a.firmware_used
    if fw_kind == "avrsim":
        # --stats: the decision-cycle summary drl-avrsim also prints on its stdout at exit,
        # where drl-field has stopped reading by then
        fw = procs.start(f"firmware-{name}", [bin_dir / "drl-avrsim", "--link", robot,
                                              "--stats", procs.logdir / f"firmware-{name}.stats",
                                              a.fw_elf], stdout=subprocess.PIPE)
    else:
        fw = procs.start(f"firmware-{name}", [bin_dir / "drl-robot-emu", "--link", robot],
                         stdout=subprocess.PIPE)
    if not wait_path(robot, fw, 15):
        die(f"{fw_kind} did not create its pty link {robot} (see {procs.logdir}/firmware-{name}.err)")
    if a.link_mode == "onboard":
        rc, sout, serr = procs.run(f"flash-{name}", [bin_dir / "drl-flash", "--port", robot,
                                                     "--timeout", "3000", policy], 180)
        if rc != 0:
            die(f"drl-flash {policy} failed: {serr.strip() or sout.strip()}")
    procs.start(f"track-{name}", [bin_dir / "drl-track", "--config", a.config, "--lcm-in", URL,
                                  "--quiet"])
    # --max-frame-age 0: drl-field stamps each frame with its place in the simulation's
    # schedule, which falls behind wall time when the host is busy, so there the "age" of a
    # frame measures the host's load, not a stale camera; frame order is still checked.
    link_cmd = [bin_dir / "drl-link", "--port", robot, "--mode", a.link_mode, "--lcm", URL,
                "--units-per-mps", a.units_per_mps, "--max-frame-age", "0", "--stale", a.stale]
    if a.link_mode == "host":
        link_cmd += ["--policy", policy]
    link = procs.start(f"link-{name}", link_cmd)
    time.sleep(0.5)  # subscribers up before the first frame
    ntrials = len(a.pose_list) * a.trials
    bound = a.max_wall_s or (ntrials * (a.trial_s + a.hide_s) * 1.3 + 20)
    csv_path = out / f"trials-{name}.csv"
    field = procs.start(f"field-{name}",
                        [bin_dir / "drl-field", "--lcm", URL, "--wheels", "-", "--tag", name,
                         "--poses", a.poses, "--trials", a.trials, "--trial-s", a.trial_s,
                         "--hide-s", a.hide_s, "--seed", a.seed, "--results", csv_path,
                         "--units-per-mps", a.units_per_mps, "--max-wall-s", bound],
                        stdin=fw.stdout)
    fw.stdout.close()  # drl-field holds the read end now
    try:
        field.wait(bound + 30)
    except subprocess.TimeoutExpired:
        print(f"drl-hil: {name}: drl-field over its time bound, stopping", file=sys.stderr)
    rc_link = link.poll()
    procs.stop_all()
    if rc_link is not None:
        print(f"drl-hil: {name}: drl-link exited early ({rc_link}); see {procs.logdir}/link-{name}.err",
              file=sys.stderr)
    rows = []
    if csv_path.exists():
        with open(csv_path) as f:
            rows = list(csv.DictReader(f))
    return rows


def write_table(out, a, results, policies):
    lines = ["# Table 3, real robot: % goals (hardware-in-the-loop)", "",
             f"{len(a.pose_list)} start poses x {a.trials} trials per scheme; a trial fails after "
             f"{a.trial_s:g} s of simulated time. Firmware: {a.firmware_used} "
             f"(link --mode {a.link_mode}); field: drl-field (Box2D, real time, synthetic camera "
             "-> drl-track -> drl-link). Paper column: Leottau et al. 2016 Table 3, real robot, "
             "7 poses x 10 trials with the best of 25 policies.", "",
             "*Same poses, simulator only*: the same start poses, trials, seeds and trial time in the "
             "simulator alone (drl-field --policy: the policy on the simulator's noisy observation "
             "every 0.2 s; no camera, tracker, link, fixed point or firmware), to separate what "
             "the loop costs from what the policy does from these poses.", "",
             "| scheme | policy | trials | goals | % goals (HIL) | same poses, simulator only | paper % (real) |",
             "|---|---|---|---|---|---|---|"]
    for name, rows in results.items():
        n = len(rows)
        g = sum(int(r["goal"]) for r in rows)
        pct = f"{100.0 * g / n:.2f}" if n else "-"
        paper = PAPER_REAL.get(name, None)
        sim = out / f"trials-sim-{name}.csv"
        simtxt = "-"
        if sim.exists():
            with open(sim) as f:
                srows = list(csv.DictReader(f))
            sg = sum(int(r["goal"]) for r in srows)
            simtxt = f"{sg}/{len(srows)} = {100.0 * sg / max(1, len(srows)):.2f}"
        lines.append(f"| {name} | `{policies[name]}` | {n} | {g} | {pct} | {simtxt} | "
                     f"{paper if paper is not None else '-'} |")
    lines += ["", "Per start pose (goals / trials; in brackets: simulator only):", "",
              "| scheme | " + " | ".join(f"pose {p}" for p in a.pose_list) + " |",
              "|---|" + "---|" * len(a.pose_list)]
    for name, rows in results.items():
        cells = []
        sim = out / f"trials-sim-{name}.csv"
        srows = list(csv.DictReader(open(sim))) if sim.exists() else []
        for p in a.pose_list:
            rp = [r for r in rows if int(r["pose"]) == p]
            sp = [r for r in srows if int(r["pose"]) == p]
            cell = f"{sum(int(r['goal']) for r in rp)}/{len(rp)}"
            if sp:
                cell += f" ({sum(int(r['goal']) for r in sp)}/{len(sp)})"
            cells.append(cell)
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    lines += ["", "Run health (last lines of each process's log in logs/):", ""]
    for name in results:
        for proc in ("field", "link"):
            f = out / "logs" / f"{proc}-{name}.err"
            last = [l for l in f.read_text().splitlines() if l.strip()][-1:] if f.exists() else []
            if last:
                lines.append(f"- {name}, {proc}: `{last[0]}`")
        stats = out / "logs" / f"firmware-{name}.stats"
        if stats.exists():
            text = stats.read_text().strip()
            lines.append(f"- {name}, firmware: `{text}` (CPU cycles per decision on the "
                         "simulated chip, Timer1, over the decisions it replied to)")
    lines += ["", "Outcomes: goal = ball crossed the goal line between the posts; out = ball or "
              "robot left the field (or the ball crossed the line outside the posts); timeout = "
              "neither within the trial time.", ""]
    (out / "table3-real.md").write_text("\n".join(lines))


def plot_run(root, out, build, procs):
    rc, _, serr = procs.run("plot", [sys.executable, "-m", "decrl.tools.hil_plot", "--log",
                                     out / "hil.lcmlog", "--build", build, "--out", out], 300)
    if rc != 0:
        print(f"drl-hil: trajectory plot failed: {serr.strip()[-500:]}", file=sys.stderr)


def main(argv):
    ap = argparse.ArgumentParser(prog="drl-hil", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    ap.add_argument("--drl", help="DRL policy (.pol or .qtab), e.g. results/ballpush/policies/drl-best.qtab")
    ap.add_argument("--crl", help="CRL policy (.pol or .qtab)")
    ap.add_argument("--out", default="results/hil", help="output folder (default results/hil)")
    ap.add_argument("--poses", default="0-6",
                    help="start poses, N, N-M or a comma list of them (default 0-6: all 7)")
    ap.add_argument("--trials", type=drl_cli.int_in(1, 1000), default=10,
                    help="trials per start pose, 1..1000 (default 10)")
    ap.add_argument("--trial-s", type=drl_cli.float_in(0, 3600, lo_open=True), default=40.0,
                    help="simulated seconds per trial before it fails, (0, 3600] (default 40)")
    ap.add_argument("--hide-s", type=drl_cli.float_in(0, 60), default=0.5,
                    help="robot out of view between trials, [0, 60] s (default 0.5)")
    ap.add_argument("--seed", type=drl_cli.int_in(0, 2**31 - 1), default=1)
    ap.add_argument("--firmware", choices=["auto", "avrsim", "emu"], default="auto",
                    help="auto: drl-avrsim if the simavr image exists, else drl-robot-emu")
    ap.add_argument("--fw-elf", help="simavr firmware image (default BUILD/firmware/atmega128-sim/drl-fw.elf)")
    ap.add_argument("--link-mode", choices=["onboard", "host"], default="onboard")
    ap.add_argument("--stale", type=drl_cli.float_in(0, 10, lo_open=True), default=0.1,
                    help="drl-link's --stale: the robot is stopped when no frame with robot and "
                         "ball came for S s of wall time (default 0.1, drl-link's). On a host "
                         "too busy to run the simulated field in real time (drl-field's pace "
                         "line below 1) the field's frames come further apart than that and "
                         "the robot is stopped between them; a larger S measures the policy, "
                         "not the host"),
    ap.add_argument("--units-per-mps", type=drl_cli.float_in(0, 1e6, lo_open=True),
                    default=500.0, help="MiaBot wheel units per m/s (default 500)")
    ap.add_argument("--build", default=os.environ.get("DRL_BUILD"), help="build tree (default $DRL_BUILD or ./build)")
    ap.add_argument("--root", help="source tree (default: found from this script)")
    ap.add_argument("--config", help="drl-track config (default config/track-sim.yml)")
    ap.add_argument("--max-wall-s", type=drl_cli.float_in(0, 1e6), default=0.0,
                    help="wall-clock bound per scheme, s (default 0: derived from the trials)")
    ap.add_argument("--no-plot", action="store_true")
    ap.add_argument("--report-only", action="store_true",
                    help="only rewrite table3-real.md and the pictures from an earlier run in --out")
    a = ap.parse_args(argv)
    policies = {k: v for k, v in (("drl", a.drl), ("crl", a.crl)) if v}
    if not policies:
        ap.error("give at least one of --drl, --crl")
    root = find_root(a)
    here = Path(__file__).resolve()
    if a.build:
        build = Path(a.build).resolve()
    elif here.parent.name == "bin" and (here.parent / "drl-link").exists():
        build = here.parent.parent  # the copy in BUILD/bin
    else:
        build = root / "build"
    bin_dir = build / "bin"
    a.config = a.config or str(root / "config" / "track-sim.yml")
    try:
        a.pose_list = pose_list(a.poses)
    except argparse.ArgumentTypeError as ex:
        ap.error(f"argument --poses: {ex}")
    need = ["drl-field", "drl-track", "drl-link", "drl-robot-emu"] + (["drl-flash"] if a.link_mode == "onboard" else [])
    for n in need:
        if not (bin_dir / n).exists():
            die(f"{bin_dir / n} missing: build first (make)")
    if not shutil.which("lcm-logger"):
        die("lcm-logger missing (Debian package liblcm-bin)")
    a.fw_elf = a.fw_elf or str(build / "firmware" / "atmega128-sim" / "drl-fw.elf")
    have_avrsim = (bin_dir / "drl-avrsim").exists() and Path(a.fw_elf).exists()
    if a.firmware == "avrsim" and not have_avrsim:
        die(f"--firmware avrsim needs {bin_dir / 'drl-avrsim'} and {a.fw_elf} (make firmware)")
    a.firmware_used = "avrsim" if (a.firmware == "avrsim" or (a.firmware == "auto" and have_avrsim)) else "emu"

    out = Path(a.out).resolve()
    if a.report_only:
        results = {}
        for name in policies:
            f = out / f"trials-{name}.csv"
            if not f.is_file():
                die(f"--report-only: {f} missing (no earlier run of {name} in --out)", 2)
            with open(f) as fh:
                results[name] = list(csv.DictReader(fh))
        write_table(out, a, results, policies)
        if not a.no_plot:
            (out / "logs").mkdir(exist_ok=True)
            plot_procs = Procs(out / "logs")
            try:
                plot_run(root, out, build, plot_procs)
            finally:
                plot_procs.stop_all()
        return 0
    enter_netns(argv)
    setup_loopback()
    drl_cli.make_dir("drl-hil", "--out", out)
    logdir = out / "logs"
    logdir.mkdir(exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="drl-hil."))
    (logdir / "pids.txt").write_text("")  # the helpers of this run, "PID NAME" a line
    procs = Procs(logdir)
    logger_procs = Procs(logdir)
    stop = {"flag": False}

    def on_sig(sig, frm):
        stop["flag"] = True
        raise KeyboardInterrupt

    for sig in END_SIGNALS:
        signal.signal(sig, on_sig)
    results, used = {}, {}
    try:
        log = out / "hil.lcmlog"
        # --lcm-url= (long form): Debian's lcm-logger 1.3.1 lists -l but its option parser lacks it.
        from decrl import constants as C  # the channel names (lcmtypes/drl_channels.h)
        channels = "|".join([C.DRL_CHANNEL_TRACK, C.DRL_CHANNEL_STATE, C.DRL_CHANNEL_CMD,
                             C.DRL_CHANNEL_SIM_POSE])
        logger_procs.start("lcm-logger", ["lcm-logger", "-q", "-f", "--lcm-url=" + URL, "-c",
                                          f"({channels})", log])
        time.sleep(0.3)
        for name, src in policies.items():
            pol = prepare_policy(bin_dir, src, work, name, a.link_mode, procs)
            used[name] = src
            procs.run(f"sim-{name}", [bin_dir / "drl-field", "--policy", src, "--tag", name,
                                      "--poses", a.poses, "--trials", a.trials, "--trial-s",
                                      a.trial_s, "--seed", a.seed, "--quiet", "--results",
                                      out / f"trials-sim-{name}.csv"], 600)
            print(f"drl-hil: {name}: {pol} on {a.firmware_used}, {len(a.pose_list)} poses x "
                  f"{a.trials} trials", file=sys.stderr)
            results[name] = run_scheme(a, bin_dir, root, name, pol, out, procs, work)
            n, g = len(results[name]), sum(int(r["goal"]) for r in results[name])
            print(f"drl-hil: {name}: {g}/{n} goals", file=sys.stderr)
    except KeyboardInterrupt:
        print("drl-hil: interrupted; stopping everything", file=sys.stderr)
    finally:
        # No second interrupt may cut the clean-up short: each helper takes at most
        # STOP_GRACE_S before SIGKILL, so this ends soon in any case.
        signal.pthread_sigmask(signal.SIG_BLOCK, END_SIGNALS)
        procs.stop_all()
        time.sleep(0.3)  # the logger takes the last messages
        logger_procs.stop_all()
        shutil.rmtree(work, ignore_errors=True)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, END_SIGNALS)
    if results and not stop["flag"]:
        write_table(out, a, results, used)
        print(f"drl-hil: wrote {out / 'table3-real.md'}", file=sys.stderr)
        if not a.no_plot:
            try:
                plot_run(root, out, build, procs)
            except KeyboardInterrupt:
                stop["flag"] = True
            finally:
                signal.pthread_sigmask(signal.SIG_BLOCK, END_SIGNALS)
                procs.stop_all()
    elif results:
        write_table(out, a, results, used)
        print(f"drl-hil: wrote {out / 'table3-real.md'} (interrupted run)", file=sys.stderr)
    return 1 if stop["flag"] or not results else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
