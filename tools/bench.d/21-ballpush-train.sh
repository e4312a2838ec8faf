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
  f="$tmp/ballpush/$scheme.summary.txt"
  sed -n "s/.*environment steps: \([0-9]*\) (\([0-9]*\) steps\/s per core).*/ballpush $scheme: \1 env steps, \2 steps\/s per core/p" "$f"
  grep "Q memory cells" "$f" | sed "s/^ */ballpush $scheme: /"
done
grep -m1 "Wall time of training" "$tmp/out.txt" | sed 's/^/ballpush /'
awk -v a="$t0" -v b="$t1" 'BEGIN { printf "ballpush reproduce (make reproduce-ballpush, with evaluation and plots): %.1f s wall\n", b - a }'
