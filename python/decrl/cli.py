"""What the Python tools' command lines share: argparse types that parse numbers strictly
(whole argument, finite, inside a range), the output-folder rule, files written whole or not
at all, and the way every tool ends on an error.

A bad number is a usage error (argparse prints the usage, names the option and the accepted
range, and exits 2). An output file whose folder does not exist gets the folder created, and
the tool says so on stderr, as the C programs do (host/cli).
"""
from __future__ import annotations

import argparse
import functools
import math
import os
import sys
import tempfile
from contextlib import contextmanager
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


def _umask():
    """The process's umask, read without changing it (Linux: /proc/self/status), else by
    setting and restoring it."""
    try:
        with open("/proc/self/status") as f:
            for line in f:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    m = os.umask(0)
    os.umask(m)
    return m


@contextmanager
def atomic(path, mode="w", **kw):
    """Opens a temporary file beside path for writing; when the block ends without an error
    the file is flushed, synced and renamed over path, so path holds either its old content
    or the whole new one, never a part (a full disk, a size limit or Ctrl-C midway leave it
    as it was). On an error the temporary file is removed and the error raised."""
    path = Path(path)
    if path.is_dir():
        raise IsADirectoryError(21, "is a directory, not a file", str(path))
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent or ".")
    except OSError as ex:  # a read-only or missing folder: name the file asked for
        raise _named(ex, path) from None
    try:
        # mkstemp's file is 0600: give it the mode the file has, or a new file's (umask)
        try:
            os.fchmod(fd, os.stat(path).st_mode & 0o7777)
        except FileNotFoundError:
            os.fchmod(fd, 0o666 & ~_umask())
        with os.fdopen(fd, mode, **kw) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException as ex:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(ex, OSError) and ex.filename in (None, tmp):
            # a write, flush or sync of the temporary file (a full disk, a size limit)
            raise _named(ex, path) from None
        raise


def _named(ex, path):
    """The same operating-system error, naming path (not a temporary file, or no file)."""
    return type(ex)(ex.errno, ex.strerror or str(ex), str(path)) if ex.errno else ex


def write_text(path, text):
    """path's new text, written atomically."""
    with atomic(path, "w", encoding="utf-8") as f:
        f.write(text)


class UsageError(ValueError):
    """A command line that cannot be carried out as given (command: the message, exit 2)."""


class FigureFormatError(UsageError):
    """A figure's file name whose suffix is not a format matplotlib writes."""


def _same(a: Path, b: Path) -> bool:
    try:
        return a.exists() and b.exists() and os.path.samefile(a, b)
    except OSError:
        return False


def refuse_inputs_as_outputs(outputs, inputs):
    """UsageError if an output file is one of the inputs (it would be replaced by what is
    made from it). outputs: {option: path or None}; inputs: paths, where a folder stands for
    the experiment files in it that the tools read (train.lcmlog, manifest.json)."""
    files = []
    for i in inputs:
        i = Path(i)
        files += [i / "train.lcmlog", i / "manifest.json"] if i.is_dir() else [i]
    for opt, out in outputs.items():
        if out is None:
            continue
        for f in files:
            if _same(Path(out), f):
                raise UsageError(f"{opt} {out} is the input {f}: refused (it would be "
                                 "overwritten)")


def savefig(fig, path, **kw):
    """A matplotlib figure saved atomically, in the format its suffix names (none: PNG); a
    suffix matplotlib cannot write is FigureFormatError, before any file is made."""
    path = Path(path)
    fmt = path.suffix.lstrip(".").lower() or "png"
    formats = fig.canvas.get_supported_filetypes()
    if fmt not in formats:
        raise FigureFormatError(f"{path}: '.{fmt}' is not a figure format (give a file name "
                                f"ending in one of: {', '.join('.' + k for k in sorted(formats))})")
    with atomic(path, "wb") as f:
        fig.savefig(f, format=fmt, **kw)


def command(prog: str):
    """Decorates a tool's main(argv): an operating-system error (a file that cannot be read
    or written, a full disk, a size limit: Python ignores SIGXFSZ, so it is EFBIG here) ends
    the tool with one line naming the file and exit 1, Ctrl-C with exit 130, a closed pipe on
    stdout quietly, a UsageError (a figure named with a suffix that is no format, an output
    that is an input) with exit 2; never a traceback."""
    def wrap(main):
        @functools.wraps(main)
        def run(argv=None):
            try:
                return main(argv)
            except KeyboardInterrupt:
                print(f"{prog}: interrupted", file=sys.stderr)
                return 130
            except UsageError as ex:
                print(f"{prog}: {ex}", file=sys.stderr)
                return 2
            except BrokenPipeError:
                try:  # the reader went away: say nothing more on stdout
                    sys.stdout = open(os.devnull, "w")
                except OSError:
                    pass
                return 1
            except OSError as ex:
                where = f"{ex.filename}: " if ex.filename else ""
                print(f"{prog}: {where}{ex.strerror or ex}", file=sys.stderr)
                return 1
        return run
    return wrap
