#!/usr/bin/env bash
# Beyond the paper: the coordinated DRL schemes (DRL-CA in both forms, DRL-Lenient) beside
# DRL-Independent and CRL, on the 3-D mountain car (25 runs x 300 episodes, seeds COORD_SEEDS,
# default 1 2 3 4) and on ball-pushing (25 runs x 1000 episodes, seeds COORD_PUSH_SEEDS,
# default 1; each scheme's best policy over 1000 greedy episodes). Into OUT/ (default
# results/coordination): mcar3d/seedN/ and ballpush/seedN/ with the LCM logs and policies,
# the figures and coordination.md (per-seed numbers, means, Wilson intervals). Extra arguments
# go to every drl-train call.
set -euo pipefail
cd "$(dirname "$0")/.."
DRL_PYTHON=${DRL_PYTHON:-$PWD/.venv/bin/python}
[ -x "$DRL_PYTHON" ] || { echo "$0: no Python environment at $DRL_PYTHON: run 'make deps' first" >&2; exit 1; }
out=${1:-results/coordination}
shift || true
bin=${DRL_BUILD:-$PWD/build}/bin
mcar_schemes=${COORD_MCAR_SCHEMES-drl drl-ca drl-ca-inc drl-lenient crl5}
push_schemes=${COORD_PUSH_SCHEMES-drl drl-ca drl-ca-inc drl-lenient crl}
mkdir -p "$out"
for seed in ${COORD_SEEDS-1 2 3 4}; do
  d="$out/mcar3d/seed$seed"
  mkdir -p "$d"
  for scheme in $mcar_schemes; do
    "$bin/drl-train" --problem mcar3d --scheme "$scheme" --seed "$seed" --quiet \
        --log "$d/$scheme.lcmlog" --policy-dir "$d/policies" "$@" > "$d/$scheme.summary.txt"
    # The authors' CA probabilities (a separate Boltzmann draw at temperature 1) as a variant.
    case $scheme in drl-ca|drl-ca-inc)
      "$bin/drl-train" --problem mcar3d --scheme "$scheme" --seed "$seed" --quiet \
          --ca-prob boltzmann --log "$d/$scheme-boltzmann.lcmlog" \
          --policy-dir "$d/policies-boltzmann" "$@" > "$d/$scheme-boltzmann.summary.txt" ;;
    esac
  done
  echo "mcar3d seed $seed: done ($d)"
done
for seed in ${COORD_PUSH_SEEDS-1}; do
  d="$out/ballpush/seed$seed"
  mkdir -p "$d"
  for scheme in $push_schemes; do
    "$bin/drl-train" --problem ballpush --scheme "$scheme" --seed "$seed" --quiet \
        --log "$d/$scheme.lcmlog" --policy-dir "$d/policies" "$@" > "$d/$scheme.summary.txt"
    "$bin/drl-eval" --problem ballpush --log "$d/eval-$scheme.lcmlog" \
        --summary "$d/eval-$scheme.txt" "$d"/policies/"$scheme"-run*.qtab 2>/dev/null
  done
  echo "ballpush seed $seed: done ($d)"
done
"$DRL_PYTHON" tools/drl_coord.py "$out" --table "$out/coordination.md"
for d in "$out"/mcar3d/seed1 "$out"/ballpush/seed1; do
  [ -d "$d" ] || continue
  logs=()
  for f in "$d"/*.lcmlog; do case $(basename "$f") in eval*|*boltzmann*) ;; *) logs+=("$f") ;; esac; done
  "$DRL_PYTHON" tools/drl_plot.py "${logs[@]}" --png "$d/curves.png" --table "$d/table.md"
done
echo
echo "== $out/coordination.md"
cat "$out/coordination.md"
