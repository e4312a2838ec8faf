#!/usr/bin/env bash
# Ball-pushing simulator speed: simulated control steps (0.2 s, 20 Box2D sub-steps each) per
# second on one core, random DRL actions, noise on, episodes reset as they end.
# Needs the build: DRL_BUILD (default build/) must hold bin/ballpush_bench.
set -euo pipefail
: "${DRL_BUILD:=build}"
bench="$DRL_BUILD/bin/ballpush_bench"
if [ ! -x "$bench" ]; then
  echo "20-ballpush-sim: $bench not found; build first (make build)" >&2
  exit 1
fi
"$bench" "${BALLPUSH_BENCH_STEPS:-100000}" 1
