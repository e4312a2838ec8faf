#!/usr/bin/env bash
# make bench: every benchmark in tools/bench.d/, in name order; each prints its own figures.
set -euo pipefail
cd "$(dirname "$0")/.."
: "${DRL_BUILD:=$PWD/build}"
export DRL_BUILD
status=0
for b in tools/bench.d/*.sh; do
  [ -e "$b" ] || continue
  echo "== bench: $(basename "$b" .sh)"
  bash "$b" || { echo "bench $(basename "$b") FAILED" >&2; status=1; }
done
exit $status
