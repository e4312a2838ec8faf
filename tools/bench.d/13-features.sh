#!/usr/bin/env bash
# Trainer speed per feature representation (drl-train --features gauss|compact|tiles; mcar3d
# compact at support 1.5 and 1, tiles at alpha 0.1 and with DRL's tuned 16 tilings, else each
# kind's defaults): environment steps
# per second per core on both problems, and the wall time of the 3-D mountain car's three
# schemes x 25 runs x 300 episodes on 2 cores per representation (target for a compact kind:
# under 8 s). Each line also gives the run-mean final paper index (drl-train's summary) and
# the first episode at the threshold, so that a speed-up bought by learning less is seen;
# learning quality itself is judged over more runs (README, "Compact features").
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${DRL_BUILD:-build}/bin
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
py=${DRL_PYTHON:-.venv/bin/python}
summary() {
  "$py" - "$1" "$2" << 'PY'
import json, sys
m = json.load(open(sys.argv[1]))
s = m["summary"]
print(f"{sys.argv[2]:<22} {s['env_steps']:9d} env steps {s['steps_per_core_s']:8.0f} "
      f"steps/s per core {m['wall_s']:7.2f} s wall, final index {s['final_index']:.2f}, "
      f"threshold at episode {s['ttt_index']}")
PY
}
# representation: label and drl-train options (each scheme's own preset values otherwise)
configs=(
  "gauss|--features gauss"
  # support 1.5: learns the mountain car as the dense features do with the paper's parameters
  "compact-1.5|--features compact --support 1.5"
  # support 1 (the robot's) with the paper's parameters
  "compact-1|--features compact --support 1"
  # tile coding's Q is a sum of binary features: the dense preset's alpha 0.2 diverges there
  "tiles|--features tiles --alpha 0.1"
  # the tiling and parameters DRL's TPE study found (config/sweeps/mcar3d-tiles-drl.toml),
  # for every scheme
  "tiles-16|--features tiles --tilings 16 --tile-width 1.8495 --alpha 0.1006 --lambda 0.6673 --epsilon 0.2320"
)
for c in "${configs[@]}"; do
  name=${c%%|*}
  read -r -a opts <<< "${c#*|}"
  t0=$(date +%s.%N)
  for scheme in drl crl5 crl9; do
    "$bin/drl-train" --problem mcar3d --scheme "$scheme" "${opts[@]}" \
      --runs 25 --jobs 2 --quiet --out "$tmp/m-$name-$scheme" > /dev/null 2> "$tmp/err" ||
      { cat "$tmp/err" >&2; exit 1; }
    summary "$tmp/m-$name-$scheme/manifest.json" "mcar3d $name $scheme"
  done
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" -v f="$name" \
    'BEGIN { printf "mcar3d %s: three schemes x 25 x 300 in %.2f s wall on 2 jobs\n", f, b - a }'
done
for feat in gauss compact tiles; do
  for scheme in drl crl; do
    "$bin/drl-train" --problem ballpush --scheme "$scheme" --features "$feat" --runs 2 \
      --episodes 200 --jobs 2 --quiet --out "$tmp/b-$feat-$scheme" > /dev/null 2> "$tmp/err" ||
      { cat "$tmp/err" >&2; exit 1; }
    summary "$tmp/b-$feat-$scheme/manifest.json" "ballpush $feat $scheme"
  done
done
