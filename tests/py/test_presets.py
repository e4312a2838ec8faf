"""The ball-pushing `authors` preset end to end: its shape, drl-eval's preset check, and the
side-by-side table of drl-presets."""
import re
import sys

from conftest import BIN, ROOT, run, tool

PRESETS = tool("drl-presets")


def train_and_eval(tmp, preset):
    """What reproduce_ballpush.sh leaves in a folder, at a tiny size."""
    out = tmp / preset
    out.mkdir()
    for scheme in ("drl", "crl"):
        r = run([BIN / "drl-train", "--problem", "ballpush", "--scheme", scheme, "--preset", preset,
                 "--runs", 1, "--episodes", 12, "--log", out / f"{scheme}.lcmlog",
                 "--policy-dir", out / "policies"])
        assert r.returncode == 0, r.stderr
        (out / f"{scheme}.summary.txt").write_text(r.stdout)
        pol = sorted((out / "policies").glob(f"{scheme}-run*.qtab"))
        select = ["--select-episodes", 2] if len(pol) > 1 else []  # refused for one policy
        r = run([BIN / "drl-eval", "--problem", "ballpush", "--preset", preset, "--episodes", 6,
                 *select, "--summary", out / f"eval-{scheme}.txt", *pol])
        assert r.returncode == 0, r.stderr
        r = run([BIN / "drl-eval", "--problem", "ballpush", "--preset", preset, "--episodes", 6,
                 "--random", scheme, "--summary", out / f"eval-random-{scheme}.txt"])
        assert r.returncode == 0, r.stderr
    return out


def test_authors_preset_shape_and_eval_check(tmp_path):
    out = train_and_eval(tmp_path, "authors")
    drl = (out / "drl.summary.txt").read_text()
    # 5 v_l actions and 3 a_w actions over 5^4 = 625 features: 625 * (5 + 3) cells (the
    # paper's text has 7 v_l actions: 6250).
    assert "Q memory cells: 5000" in drl
    assert "Q memory cells: 9375" in (out / "crl.summary.txt").read_text()
    # An authors-preset policy evaluated under the paper preset is refused, with the reason.
    pol = sorted((out / "policies").glob("drl-run*.qtab"))
    r = run([BIN / "drl-eval", "--problem", "ballpush", "--episodes", 2, *pol])
    assert r.returncode == 2
    assert "trained with another --preset" in r.stderr
    r = run([BIN / "drl-train", "--problem", "ballpush", "--scheme", "drl", "--preset", "author",
             "--runs", 1, "--episodes", 1])
    assert r.returncode != 0 and "authors" in r.stderr


def test_presets_table(tmp_path):
    paper = train_and_eval(tmp_path, "paper")
    authors = train_and_eval(tmp_path, "authors")
    r = run([sys.executable, PRESETS, "--paper", paper, "--other", authors])
    assert r.returncode == 0, r.stderr
    # The best-policy row of each scheme carries each folder's own drl-eval figure.
    for scheme in ("drl", "crl"):
        want = []
        for folder in (paper, authors):
            m = re.search(r"= ([0-9.]+) %", (folder / f"eval-{scheme}.txt").read_text())
            want.append(f"{float(m.group(1)):.2f}")
        row = [ln for ln in r.stdout.splitlines()
               if ln.startswith(f"| {scheme.upper()} | best policy")]
        assert len(row) == 1
        cells = [c.strip() for c in row[0].split("|")]
        assert cells[3:5] == want
    assert "order (best DRL policy above best CRL policy)" in r.stdout
    # A folder without the summaries is a clear error, not a traceback.
    r = run([sys.executable, PRESETS, "--paper", tmp_path / "none", "--other", authors])
    assert r.returncode != 0 and "Traceback" not in r.stderr
    assert "reproduce_ballpush.sh" in r.stderr
