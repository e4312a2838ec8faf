"""drl-plot on generated logs: a figure, a table with the paper beside ours, and
clear errors for files that are not usable."""
import struct
import sys

from conftest import ROOT, run, tool

PLOT = tool("drl-plot")


def test_figure_and_table(small_logs, tmp_path):
    png, md = tmp_path / "fig3.png", tmp_path / "table2.md"
    r = run([sys.executable, PLOT, *small_logs, "--png", png, "--table", md])
    assert r.returncode == 0, r.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    w, h = struct.unpack(">II", png.read_bytes()[16:24])
    assert w > 600 and h > 300
    text = md.read_text()
    rows = [l for l in text.splitlines() if l.startswith("| ")]
    assert [r.split("|")[1].strip() for r in rows[1:]] == ["DRL", "CRL-5a", "CRL-9a"]
    assert "-205.49" in text and "-221.47" in text and "-240.91" in text  # the paper's
    assert "3 x 8" in text
    assert "17496 / 17496" in text and "26244 / 26244" in text
    assert "joint-goal" in text


def test_not_an_lcm_log(tmp_path):
    bad = tmp_path / "bad.lcmlog"
    bad.write_bytes(b"this is not a log at all")
    r = run([sys.executable, PLOT, bad, "--png", tmp_path / "x.png"])
    assert r.returncode == 1
    assert "not an LCM log" in r.stderr


def test_missing_file(tmp_path):
    r = run([sys.executable, PLOT, tmp_path / "none.lcmlog", "--table", tmp_path / "t.md"])
    assert r.returncode == 1
    assert "no such file" in r.stderr


def test_log_without_episodes(tmp_path):
    # A valid LCM log holding one event on another channel.
    import lcm
    path = tmp_path / "other.lcmlog"
    log = lcm.EventLog(str(path), "w", overwrite=True)
    log.write_event(0, "SOMETHING_ELSE", b"\x00\x01")
    log.close()
    r = run([sys.executable, PLOT, path, "--table", tmp_path / "t.md"])
    assert r.returncode == 1
    assert "holds no drl_episode_t" in r.stderr


def test_nothing_to_do(small_logs):
    r = run([sys.executable, PLOT, small_logs[0]])
    assert r.returncode == 2
    assert "nothing to do" in r.stderr


def _figure(logs, problem):
    from decrl import logs as drl_logs
    from decrl.tools import plot
    groups = [g for key, g in drl_logs.load(logs).items() if key[0] == problem]
    return plot.figure_curves(groups, problem)


def test_short_mountain_car_figure_is_readable(small_logs):
    """8 episodes: integer episode ticks, more than the two decade labels on the symlog axis,
    the title inside the figure and promising no paper mark (all lie past episode 8)."""
    import matplotlib.pyplot as plt
    fig = _figure(small_logs, "mcar3d")
    try:
        fig.canvas.draw()
        title = fig._suptitle.get_text()
        assert "triangle" not in title and "dashed" not in title
        box = fig._suptitle.get_window_extent()
        assert box.x0 >= 0 and box.x1 <= fig.bbox.width
        for ax in fig.axes:
            xs = [t for t in ax.get_xticks() if 1 <= t <= 8]
            assert xs and all(float(t).is_integer() for t in xs)
            lo, hi = ax.get_ylim()
            labels = [t.get_text() for t in ax.get_yticklabels()
                      if lo <= t.get_position()[1] <= hi and t.get_text()]
            assert len(labels) >= 4, labels
            assert "-100" in labels and "-1000" in labels
    finally:
        plt.close(fig)


def test_ballpush_title_fits(tmp_path, drl_train):
    import matplotlib.pyplot as plt
    log = tmp_path / "b.lcmlog"
    r = run([drl_train, "--problem", "ballpush", "--scheme", "drl", "--runs", 1,
             "--episodes", 3, "--quiet", "--log", log])
    assert r.returncode == 0, r.stderr
    fig = _figure([log], "ballpush")
    try:
        fig.canvas.draw()
        box = fig._suptitle.get_window_extent()
        assert box.x0 >= 0 and box.x1 <= fig.bbox.width, (box, fig.bbox)
    finally:
        plt.close(fig)
