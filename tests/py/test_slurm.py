"""drl-sweep's slurm backend on a real single-node cluster (tools/slurm-local.sh) in a private
network namespace: the same results.csv as the local backend, job arrays with %A_%a output
names, and a failed task reported (its gather job cancelled, not left waiting)."""
import csv
import json
import os
import re
import shutil
import signal
import subprocess
import sys

import pytest

from conftest import BUILD, ROOT, tool
from test_sweep import GRID, read_results

SWEEP = tool("drl-sweep")
ENV = dict(os.environ, DRL_BUILD=str(BUILD))


def have_slurm():
    return all(shutil.which(p) or os.path.exists(f"/usr/sbin/{p}")
               for p in ("sbatch", "slurmctld", "slurmd", "munged"))


# A one-node cluster per test takes a minute or two: `make test-slurm` runs these (with the
# packages of make deps-slurm), `make test` leaves them out, on every machine alike.
SLURM_SKIP = "Slurm tests run with make test-slurm (DRL_TEST_SLURM=1, Slurm installed)"


def slurm_wanted():
    return os.environ.get("DRL_TEST_SLURM") == "1" and have_slurm()


@pytest.mark.skipif(not slurm_wanted(), reason=SLURM_SKIP)
def test_slurm_backend_matches_local(tmp_path):
    if subprocess.run(["unshare", "--net", "true"], capture_output=True).returncode != 0:
        pytest.skip("no private network namespace here (needs root or user namespaces)")
    spec = tmp_path / "s.toml"
    spec.write_text(GRID)
    fail_spec = tmp_path / "f.toml"
    fail_spec.write_text(GRID.replace('schemes = ["drl", "crl5"]', 'schemes = ["drl"]')
                         .replace("lambda = [0.9, 0.95]", "lambda = [0.9]"))
    blocker = tmp_path / "fail/experiments/drl/alpha_0.3__lambda_0.9/seed1"
    blocker.parent.mkdir(parents=True)
    blocker.write_text("a file where the experiment folder goes")
    r = subprocess.run([sys.executable, SWEEP, "run", spec, "--backend", "local", "--out",
                        tmp_path / "local"], capture_output=True, text=True, env=ENV)
    assert r.returncode == 0, r.stderr
    script = f"""
set -u
ip link set lo up
export SLURM_LOCAL_DIR={tmp_path}/cluster
cd {ROOT}
trap 'tools/slurm-local.sh down' EXIT
trap 'exit 143' TERM
tools/slurm-local.sh up || exit 10
eval "$(tools/slurm-local.sh env)"
{sys.executable} {SWEEP} run {spec} --backend slurm --throttle 3 --time 00:10:00 \\
    --mem 400M --out {tmp_path}/slurm
echo "rc_ok=$?"
{sys.executable} {SWEEP} run {fail_spec} --backend slurm --out {tmp_path}/fail
echo "rc_fail=$?"
squeue -h -o '%i %T %j' | sed 's/^/queue: /'
"""
    # its own session, so that on a timeout SIGTERM reaches drl-sweep too and the script's trap
    # takes the daemons down
    p = subprocess.Popen(["unshare", "--net", "bash", "-c", script], stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, env=ENV, start_new_session=True)
    try:
        out, _ = p.communicate(timeout=600)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGTERM)
        out, _ = p.communicate(timeout=60)
        pytest.fail(f"the slurm sweep took over 600 s:\n{out}")
    assert "rc_ok=0" in out, out
    assert read_results(tmp_path / "slurm" / "results.csv") == \
        read_results(tmp_path / "local" / "results.csv")
    d = tmp_path / "slurm" / "slurm" / "run"
    jobs = json.loads((d / "jobs.json").read_text())
    assert jobs["tasks"] == 8
    names = sorted(p.name for p in d.glob("*.out"))
    assert sum(bool(re.fullmatch(rf"{jobs['array']}_\d+\.out", n)) for n in names) == 8
    assert f"gather_{jobs['gather']}.out" in names  # the afterok gather step ran
    # the failing sweep: reported, rc 1, its gather job cancelled rather than left queued
    assert "rc_fail=1" in out and "1 evaluation(s) failed: drl/alpha_0.3__lambda_0.9/seed1" \
        in out
    assert "queue:" not in out
    assert [r["status"] for r in csv.DictReader(open(tmp_path / "fail" / "results.csv"))] \
        == ["ok", "failed"]
