"""drl-avr-profile: where the cycles of the robot's greedy decisions go, by function and line.

    drl-avr-profile POLICY.pol STATES.txt [-n 200] [--out DIR] [--build DIR] [--cflags=FLAGS]
                   [--lines 25]

Bakes POLICY and n states spread evenly over STATES (one per line, as drl-states
writes them) into firmware/profile/qeval_profile.c, builds it for the ATmega128 core as the
drl-fw-profile target of firmware/CMakeLists.txt (the firmware's flags: -Os, the evaluator at
-O2; --cflags=FLAGS adds e.g. -DQEVAL_DECIDE_FAST=0), runs it in libsimavr with drl-avrprof
(BUILD/bin), and prints the cycles per decision by function and by source line. Set-up (qeval_open's CRC check, start-up
code) is left out of the per-decision figures. A calibration call of known cost checks the
profiler itself; the script fails if it is off. Files go to DIR (default: a temporary one).
"""
from __future__ import annotations

import argparse
import bisect
import collections
import os
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

from decrl import cli as drl_cli

ROOT = drl_cli.source_root()
FW = ROOT / "firmware"
CALIB_CYCLES = 10000  # firmware/profile/qeval_profile.c, PROFILE_CALIB_CYCLES
RET_CYCLES = 4        # ret on a core with a 16-bit program counter
SETUP = ("main", "qeval_open", "crc_mem", "crc32_update", "profile_calibrate",
         "profile_open_failed")
class ProfileError(Exception):
    pass


def read_states(path, ndims, n):
    rows = []
    try:
        text = Path(path).read_text()
    except UnicodeDecodeError:
        raise ProfileError(f"{path}: not a text file of states (one state a line, drl-states)") \
            from None
    for k, line in enumerate(text.splitlines(), 1):
        if not line.strip():
            continue
        vals = line.split()
        if len(vals) != ndims:
            raise ProfileError(f"{path}:{k}: {len(vals)} numbers, the policy has {ndims} dimensions")
        try:
            rows.append([float(v) for v in vals])
        except ValueError as ex:
            raise ProfileError(f"{path}:{k}: {ex}") from None
    if not rows:
        raise ProfileError(f"{path}: no states")
    return [rows[i * len(rows) // n] for i in range(n)]


def write_data(path, pol, states, ndims):
    words = [struct.unpack("<I", struct.pack("<f", v))[0] for s in states for v in s]
    with open(path, "w") as f:
        f.write("/* written by drl-avr-profile */\n#include <avr/pgmspace.h>\n#include <stdint.h>\n")
        f.write(f"#define PROFILE_POL_LEN {len(pol)}u\n#define PROFILE_NDIMS {ndims}\n")
        f.write(f"#define PROFILE_NSTATES {len(states)}u\n")
        f.write("static const uint8_t profile_pol[] PROGMEM __attribute__((aligned(4))) = {\n")
        f.write(",".join(str(b) for b in pol) + "};\n")
        f.write("static const uint32_t profile_states[] PROGMEM = {\n")
        f.write(",".join(f"0x{w:08x}ul" for w in words) + "};\n")


def symbols(elf):
    out = []
    for line in subprocess.check_output(["avr-nm", "-n", str(elf)], text=True).splitlines():
        p = line.split()
        if len(p) == 3 and p[1] in "tTwW":
            out.append((int(p[0], 16), p[2]))
    return out


@drl_cli.command("drl-avr-profile")
def main(argv=None):
    ap = argparse.ArgumentParser(prog="drl-avr-profile", description=__doc__.split("\n")[0])
    ap.add_argument("policy", help=".pol file (drl-export)")
    ap.add_argument("states", help="states, one per line (drl-states)")
    ap.add_argument("-n", type=drl_cli.int_in(1, 2000), default=200,
                    help="decisions to profile, 1..2000 (default 200)")
    ap.add_argument("--out", help="directory for the generated files, kept (default: a temporary one, removed)")
    ap.add_argument("--build", default=str(drl_cli.build_dir()),
                    help="the CMake build tree with bin/drl-avrprof (default: build)")
    ap.add_argument("--cflags", default="", help="extra avr-gcc flags, e.g. -DQEVAL_DECIDE_FAST=0")
    ap.add_argument("--lines", type=drl_cli.int_in(0, 100000), default=25,
                    help="source lines to list (default 25)")
    args = ap.parse_args(argv)
    try:
        return run(args)
    except ProfileError as ex:
        print(f"drl-avr-profile: {ex}", file=sys.stderr)
        return 1
    except OSError as ex:
        where = f"{ex.filename}: " if ex.filename else ""
        print(f"drl-avr-profile: {where}{ex.strerror or ex}", file=sys.stderr)
        return 1


def run(args):
    pol = Path(args.policy).read_bytes()
    if len(pol) < 64 or pol[:4] != b"DPOL":
        raise ProfileError(f"{args.policy}: not a .pol file")
    ndims = pol[44]
    states = read_states(args.states, ndims, args.n)
    prof = Path(args.build) / "bin" / "drl-avrprof"
    if not prof.exists():
        raise ProfileError(f"{prof} missing: build first (make)")
    if args.out:
        return profile(args, pol, states, ndims, prof,
                       drl_cli.make_dir("drl-avr-profile", "--out", args.out))
    # Without --out the generated files and the image's build go to a temporary folder that
    # is removed afterwards, whatever happens.
    with tempfile.TemporaryDirectory(prefix="drl-avr-profile.") as tmp:
        return profile(args, pol, states, ndims, prof, Path(tmp))


def profile(args, pol, states, ndims, prof, out):
    write_data(out / "profile_data.h", pol, states, ndims)
    # The image is firmware/CMakeLists.txt's drl-fw-profile target: the firmware's own flags
    # and sources, configured with the avr-gcc toolchain in OUT/avr.
    avr = out / "avr"
    configure = ["cmake", "-S", str(FW), "-B", str(avr), "-G", "Ninja",
                 f"-DCMAKE_TOOLCHAIN_FILE={ROOT / 'cmake' / 'avr-gcc.cmake'}",
                 f"-DDRL_FW_OUT={avr / 'out'}", f"-DDRL_FW_PROFILE_DATA={out}",
                 f"-DDRL_FW_EXTRA_CFLAGS={';'.join(args.cflags.split())}"]
    for cmd in (configure, ["cmake", "--build", str(avr), "--target", "drl-fw-profile"]):
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode:
            raise ProfileError(f"{' '.join(cmd[:3])} failed:\n{r.stdout}{r.stderr}")
    elf = avr / "out" / "profile" / "drl-fw.elf"
    r = subprocess.run([str(prof), str(elf), str(out / "profile.tsv")], capture_output=True,
                       text=True)
    if r.returncode:
        raise ProfileError(f"drl-avrprof: {r.stdout.strip()} {r.stderr.strip()}")
    hist = [(int(a, 16), int(c)) for a, c in
            (line.split("\t") for line in (out / "profile.tsv").read_text().splitlines())]
    syms = symbols(elf)
    starts = [a for a, _ in syms]
    per_fn = collections.Counter()
    for pc, c in hist:
        i = bisect.bisect_right(starts, pc) - 1
        per_fn[syms[i][1] if i >= 0 else "?"] += c
    total = sum(c for _, c in hist)
    if per_fn["profile_open_failed"]:
        raise ProfileError(f"{args.policy}: the firmware's qeval_open refused it")
    calib = per_fn["profile_calibrate"]
    if calib != CALIB_CYCLES + RET_CYCLES:
        raise ProfileError(f"calibration off: profile_calibrate took {calib} cycles, "
                           f"expected {CALIB_CYCLES + RET_CYCLES}")

    def setup(name):
        return name in SETUP or name.startswith(("__", ".do"))

    dec = {k: v for k, v in per_fn.items() if not setup(k)}
    dec_total = sum(dec.values())
    n = len(states)
    summary = next((ln for ln in r.stdout.splitlines() if ln.startswith("cycles ")), "")
    print(f"{n} decisions, {ndims} dimensions; drl-avrprof: {summary}")
    print(f"cycles per decision: {dec_total / n:.0f} ({dec_total / n / 14745.6:.2f} ms at "
          f"14.7456 MHz); calibration {calib} cycles as expected")
    print(f"\n{'function':<28}{'cycles/decision':>16}{'share':>8}")
    for k, v in sorted(dec.items(), key=lambda kv: -kv[1]):
        print(f"{k:<28}{v / n:>16.0f}{100 * v / dec_total:>7.1f}%")
    addrs = [hex(pc) for pc, _ in hist]
    where = subprocess.check_output(["avr-addr2line", "-e", str(elf), *addrs], text=True).splitlines()
    # the assembly kernels carry no line information: listed by name
    asm = {ln.split()[1].rstrip(",") for ln in (FW / "qeval" / "mac_avr.S").read_text().splitlines()
           if ln.strip().startswith((".global", "KERNEL "))}
    per_line = collections.Counter()
    for (pc, c), w in zip(hist, where):
        i = bisect.bisect_right(starts, pc) - 1
        if i >= 0 and not setup(syms[i][1]):
            name = syms[i][1]
            per_line[f"{name} " + ("(mac_avr.S)" if name in asm else w.split("/")[-1])] += c
    print(f"\n{'function, source line':<48}{'cycles/decision':>16}")
    for k, v in per_line.most_common(args.lines):
        print(f"{k:<48}{v / n:>16.0f}")
    print(f"\nfiles in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
