#!/usr/bin/env bash
# drl-sweep's two backends on the same machine: wall time of one sweep through --backend local
# and through --backend slurm on a one-node cluster (tools/slurm-local.sh, in a private network
# namespace), and whether their results.csv agree (wall times aside). A 3 x 3 grid (alpha x
# lambda) x 3 schemes x SWEEP_BENCH_RUNS (default 5) runs x SWEEP_BENCH_EPISODES (default 300)
# episodes; SWEEP_BENCH_RUNS=25 is the full-size comparison (tens of minutes per backend).
# Smaller tasks make Slurm's fixed cost per task weigh more, so the default is the harder
# case. Target: slurm within 1.2x of local. Skipped without the Slurm packages (make deps-slurm) or namespaces.
set -euo pipefail
cd "$(dirname "$0")/../.."
: "${DRL_BUILD:=$PWD/build}"
export DRL_BUILD
PY=${DRL_PYTHON:-$PWD/.venv/bin/python}
if ! command -v sbatch > /dev/null || ! unshare --net true 2> /dev/null; then
  echo "60-sweep-backends: skipped (needs make deps-slurm and unshare --net)"
  exit 0
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/spec.toml" << SPEC
[sweep]
problem = "mcar3d"
schemes = ["drl", "crl5", "crl9"]
runs = ${SWEEP_BENCH_RUNS:-5}
episodes = ${SWEEP_BENCH_EPISODES:-300}
seed = 1

[grid]
alpha = [0.1, 0.2, 0.3]
lambda = [0.9, 0.95, 0.99]
SPEC
unshare --net bash -c "
set -euo pipefail
ip link set lo up
export SLURM_LOCAL_DIR=$tmp/cluster
tools/slurm-local.sh up > /dev/null
eval \"\$(tools/slurm-local.sh env)\"
t0=\$(date +%s.%N)
$PY -m decrl.tools.sweep run $tmp/spec.toml --backend local --out $tmp/local > /dev/null 2>&1
t1=\$(date +%s.%N)
$PY -m decrl.tools.sweep run $tmp/spec.toml --backend slurm --out $tmp/slurm > /dev/null 2>&1
t2=\$(date +%s.%N)
tools/slurm-local.sh down > /dev/null
awk -v a=\$t0 -v b=\$t1 -v c=\$t2 'BEGIN { l = b - a; s = c - b;
  printf \"sweep local %.1f s wall, slurm %.1f s wall, ratio %.2f (target <= 1.2)\n\", l, s, s / l }'
"
"$PY" - "$tmp/local/results.csv" "$tmp/slurm/results.csv" << 'PY'
import csv, sys
rows = [[{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(open(p))]
        for p in sys.argv[1:]]
print("sweep results.csv local == slurm (wall times aside):", rows[0] == rows[1])
sys.exit(0 if rows[0] == rows[1] else 1)
PY
