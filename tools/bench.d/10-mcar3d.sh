#!/usr/bin/env bash
# 3-D mountain car: the whole `make train` experiment (tools/reproduce_mcar3d.sh: 3 schemes x
# 25 runs x 300 episodes, plots and table) timed, with environment steps per second per core
# for each scheme. Target: the three schemes in under 60 s on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
t0=$(date +%s.%N)
MCAR3D_EXTRA_SEEDS="" tools/reproduce_mcar3d.sh "$tmp/mcar3d" --quiet > "$tmp/out.txt"
t1=$(date +%s.%N)
for scheme in drl crl5 crl9; do
  # the experiment's manifest (JSON) holds the numbers; no scraping of the printed summary
  "${DRL_PYTHON:-.venv/bin/python}" - "$tmp/mcar3d/$scheme/manifest.json" "$scheme" << 'PY'
import json, sys
m = json.load(open(sys.argv[1]))
s = m["summary"]
print(f"mcar3d {sys.argv[2]:<5} {s['env_steps']:9d} env steps  {s['steps_per_core_s']:7.0f} "
      f"steps/s per core  {m['wall_s']:6.2f} s wall")
PY
done
grep -m1 "Wall time of the three schemes" "$tmp/out.txt" | sed 's/^/mcar3d /'
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "mcar3d reproduce (make reproduce-mcar3d, with plots): %.1f s wall\n", b - a }'
