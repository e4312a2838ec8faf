#!/usr/bin/env bash
# Ball-pushing: the whole `make train` experiment (tools/reproduce_ballpush.sh: 2 schemes x 25
# runs x 1000 episodes, best-of-25 evaluation over 1000 episodes, random baseline, plots) timed,
# with environment steps per second per core. Target: training in under 2 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
t0=$(date +%s.%N)
tools/reproduce_ballpush.sh "$tmp/ballpush" --quiet > "$tmp/out.txt"
t1=$(date +%s.%N)
for scheme in drl crl; do
  "${DRL_PYTHON:-.venv/bin/python}" - "$tmp/ballpush/$scheme/manifest.json" "$scheme" << 'PY'
import json, sys
s = json.load(open(sys.argv[1]))["summary"]
print(f"ballpush {sys.argv[2]}: {s['env_steps']} env steps, {s['steps_per_core_s']:.0f} steps/s "
      f"per core")
print(f"ballpush {sys.argv[2]}: Q memory cells: {s['q_cells']}")
PY
done
grep -m1 "Wall time of training" "$tmp/out.txt" | sed 's/^/ballpush /'
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "ballpush reproduce (make reproduce-ballpush, with evaluation and plots): %.1f s wall\n", b - a }'
