"""A reproduction script run again goes on where it stopped: the experiments that finished
are kept (not retrained), one killed part way is finished from its finished runs, and an
experiment of other options in the same folder is replaced."""
import json
import os
import re

from conftest import ROOT, run

SCRIPT = ROOT / "tools" / "reproduce_mcar3d.sh"
ARGS = ["--runs", 2, "--episodes", 3, "--quiet", "--jobs", 1]
ENV = {**os.environ, "MCAR3D_EXTRA_SEEDS": ""}
DIRS = ["drl", "crl5", "crl9"]


def manifests(out):
    return {d: json.loads((out / d / "manifest.json").read_text()) for d in DIRS}


def test_rerun_keeps_finishes_and_replaces(tmp_path):
    out = tmp_path / "out"
    r = run([SCRIPT, out, *ARGS], env=ENV, timeout=300)
    assert r.returncode == 0, r.stderr
    first = manifests(out)
    assert all(m["status"] == "complete" for m in first.values())
    summary = (out / "crl5.summary.txt").read_text()
    # again, the same options: nothing retrained, the tables made again
    r = run([SCRIPT, out, *ARGS], env=ENV, timeout=300)
    assert r.returncode == 0, r.stderr
    kept = re.findall(r"reproduce_mcar3d.sh: (\S+) holds this experiment \((\S+)\), complete: "
                      r"kept", r.stderr)
    assert sorted(k for k, _ in kept) == sorted(str(out / d) for d in DIRS), r.stderr
    assert manifests(out) == first  # not one byte rewritten (start times included)
    assert (out / "crl5.summary.txt").read_text() == summary
    assert summary.splitlines()[0] in r.stdout  # the kept experiments' summaries shown
    # DRL killed after its first run: the manifest says so, the run's records stay
    m = out / "drl/manifest.json"
    man = json.loads(m.read_text())
    man["status"] = "interrupted"
    man["run_results"] = man["run_results"][:1]
    m.write_text(json.dumps(man, indent=1))
    r = run([SCRIPT, out, *ARGS], env=ENV, timeout=300)
    assert r.returncode == 0, r.stderr
    assert re.search(r"out/drl holds this experiment \(mcar3d-drl-\w+-s1-n2\), interrupted: "
                     r"finishing it", r.stderr), r.stderr
    assert len(re.findall("complete: kept", r.stderr)) == 2
    again = manifests(out)
    assert again["drl"]["status"] == "complete"
    # the same learning as uninterrupted (times aside)
    def learned(m):
        return {k: v for k, v in m["summary"].items() if k not in ("cpu_s", "steps_per_core_s")}
    assert learned(again["drl"]) == learned(first["drl"])
    def runs(m):
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in m["run_results"]]
    assert runs(again["drl"]) == runs(first["drl"])
    # other options: every experiment is another one, trained anew in place
    r = run([SCRIPT, out, "--runs", 2, "--episodes", 4, "--quiet", "--jobs", 1], env=ENV,
            timeout=300)
    assert r.returncode == 0, r.stderr
    assert "holds this experiment" not in r.stderr
    assert all(m["episodes"] == 4 for m in manifests(out).values())
