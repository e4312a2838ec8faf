"""drl-hil's table (table3-real.md), rewritten by --report-only from a run's files: goals per
scheme and per start pose counted from trials-<scheme>.csv, and the decision-cycle summary the
simulated chip left in logs/firmware-<scheme>.stats (drl-avrsim --stats) in the run health."""
from conftest import BIN, program, run

HEADER = "tag,trial,pose,outcome,goal,goal_y,t_s,steps\n"


def write_run(out, with_stats):
    (out / "logs").mkdir(parents=True)
    # pose 0: a goal and a timeout; pose 1: a goal -> 2 of 3, 1/2 and 1/1
    (out / "trials-drl.csv").write_text(HEADER + "drl,0,0,goal,1,0.01,7.4,222\n"
                                        "drl,1,0,timeout,0,0,40.0,1200\n"
                                        "drl,0,1,goal,1,-0.02,9.0,270\n")
    (out / "logs" / "field-drl.err").write_text("drl-field: drl: 2/3 goals, 1700 frames\n")
    if with_stats:
        (out / "logs" / "firmware-drl.stats").write_text(
            "decisions 42 cycles mean 13000 min 9000 max 20000\n")


def report(out):
    program("drl-hil")
    r = run([BIN / "drl-hil", "--report-only", "--no-plot", "--drl", "p.qtab", "--out", out,
             "--poses", "0-1", "--trials", "2"], timeout=60)
    assert r.returncode == 0, r.stderr
    return (out / "table3-real.md").read_text()


def test_table_counts_and_decision_cycles(tmp_path):
    write_run(tmp_path, with_stats=True)
    t = report(tmp_path)
    assert "| drl | `p.qtab` | 3 | 2 | 66.67 |" in t
    assert "| drl | 1/2 | 1/1 |" in t
    assert "- drl, firmware: `decisions 42 cycles mean 13000 min 9000 max 20000`" in t
    assert "- drl, field: `drl-field: drl: 2/3 goals, 1700 frames`" in t


def test_no_stats_no_firmware_line(tmp_path):
    # drl-robot-emu runs have no cycle counts: the table says nothing of them
    write_run(tmp_path, with_stats=False)
    t = report(tmp_path)
    assert "firmware:" not in t.split("Run health")[1]
