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
  f="$tmp/mcar3d/$scheme.summary.txt"
  steps=$(sed -n 's/.*environment steps: \([0-9]*\) (\([0-9]*\) steps\/s per core).*/\1 \2/p' "$f")
  wall=$(sed -n 's/.*wall time: \([0-9.]*\) s.*/\1/p' "$f")
  set -- $steps
  printf 'mcar3d %-5s %9d env steps  %7d steps/s per core  %6.2f s wall\n' "$scheme" "$1" "$2" "$wall"
done
grep -m1 "Wall time of the three schemes" "$tmp/out.txt" | sed 's/^/mcar3d /'
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "mcar3d reproduce (make reproduce-mcar3d, with plots): %.1f s wall\n", b - a }'
