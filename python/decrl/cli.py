"""What the Python tools' command lines share: argparse types that parse numbers strictly
(whole argument, finite, inside a range) and the output-folder rule.

A bad number is a usage error (argparse prints the usage, names the option and the accepted
range, and exits 2). An output file whose folder does not exist gets the folder created, and
the tool says so on stderr, as the C programs do (host/cli).
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path


def int_in(lo: int, hi: int | None = None):
    """argparse type: an integer in lo..hi (hi None: no upper bound)."""
    want = f"an integer in {lo}..{hi}" if hi is not None else f"an integer >= {lo}"

    def parse(s: str) -> int:
        try:
            if s != s.strip():
                raise ValueError
            v = int(s, 10)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{s!r} is not an integer; wants {want}") from None
        if v < lo or (hi is not None and v > hi):
            raise argparse.ArgumentTypeError(f"{s} is out of range; wants {want}")
        return v

    parse.__name__ = "integer"
    return parse


def float_in(lo: float, hi: float, lo_open: bool = False):
    """argparse type: a finite number in [lo, hi] ((lo, hi] with lo_open); NaN, infinities and
    trailing characters are refused."""
    want = f"a number in {'(' if lo_open else '['}{lo:g}, {hi:g}]"

    def parse(s: str) -> float:
        try:
            if s != s.strip():
                raise ValueError
            v = float(s)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{s!r} is not a number; wants {want}") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{s} is not finite; wants {want}")
        if v < lo or v > hi or (lo_open and v == lo):
            raise argparse.ArgumentTypeError(f"{s} is out of range; wants {want}")
        return v

    parse.__name__ = "number"
    return parse


def make_dir(prog: str, opt: str, d) -> Path:
    """Creates folder d (and its parents) if missing, saying so on stderr."""
    d = Path(d)
    if d.exists():
        if not d.is_dir():
            raise OSError(f"{opt}: {d} exists and is not a directory")
        return d
    d.mkdir(parents=True, exist_ok=True)
    print(f"{prog}: created directory {d} for {opt}", file=sys.stderr)
    return d


def output_file(prog: str, opt: str, path) -> Path:
    """The folder rule for an output file: its folder is created (with a message) if missing."""
    p = Path(path)
    if str(p.parent) not in ("", "."):
        make_dir(prog, opt, p.parent)
    return p


def source_root() -> Path:
    """The project's source tree (the package is installed editable from python/decrl/)."""
    return Path(__file__).resolve().parents[2]


def build_dir() -> Path:
    """The C build the tools run: $DRL_BUILD, else build/ of the source tree."""
    import os
    return Path(os.environ.get("DRL_BUILD") or source_root() / "build")


def program(name: str) -> Path:
    """The build's program bin/NAME (drl-train, drl-eval, ...)."""
    return build_dir() / "bin" / name
