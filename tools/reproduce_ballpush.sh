#!/usr/bin/env bash
# The paper's ball-pushing comparison (Fig. 4, Table 3 sim column): DRL and CRL, 25 runs x 1000
# episodes each, then the best of each scheme's 25 final policies over 1000 new greedy episodes,
# and a random-policy baseline. Into OUT/ (default results/ballpush): training and evaluation
# LCM logs, policies/, fig4.png, table3.md, trajectories.png. Extra arguments go to drl-train.
# PRESET=authors (default paper) trains and evaluates with the authors' code conventions instead
# of the paper's text, and adds the paper preset's results (from PAPER_OUT, default
# results/ballpush) beside its own in table3.md.
set -euo pipefail
cd "$(dirname "$0")/.."
# Python tools run from the project's virtual environment (made by `make deps`).
DRL_PYTHON=${DRL_PYTHON:-$PWD/.venv/bin/python}
[ -x "$DRL_PYTHON" ] || { echo "$0: no Python environment at $DRL_PYTHON: run 'make deps' first" >&2; exit 1; }
out=${1:-results/ballpush}
shift || true
bin=${DRL_BUILD:-$PWD/build}/bin
mkdir -p "$out"
start=$(date +%s.%N)
preset=${PRESET:-paper}
for scheme in drl crl; do
  "$bin/drl-train" --problem ballpush --scheme "$scheme" --preset "$preset" \
      --log "$out/$scheme.lcmlog" --policy-dir "$out/policies" "$@" | tee "$out/$scheme.summary.txt"
done
train_end=$(date +%s.%N)
for scheme in drl crl; do
  "$bin/drl-eval" --problem ballpush --preset "$preset" --log "$out/eval-$scheme.lcmlog" \
      --summary "$out/eval-$scheme.txt" "$out"/policies/"$scheme"-run*.qtab
  "$bin/drl-eval" --problem ballpush --preset "$preset" --random "$scheme" \
      --log "$out/eval-random-$scheme.lcmlog" --summary "$out/eval-random-$scheme.txt"
done
"$DRL_PYTHON" tools/drl_plot.py "$out/drl.lcmlog" "$out/crl.lcmlog" \
    --eval "$out"/eval-drl.lcmlog "$out"/eval-crl.lcmlog "$out"/eval-random-drl.lcmlog \
           "$out"/eval-random-crl.lcmlog \
    --png "$out/fig4.png" --table "$out/table3.md"
"$DRL_PYTHON" tools/drl_trajectories.py "$out/eval-drl.lcmlog" "$out/eval-crl.lcmlog" \
    --png "$out/trajectories.png"
awk -v a="$start" -v b="$train_end" -v n="$(nproc)" \
    'BEGIN { printf "\nWall time of training both schemes (drl-train only): %.1f s on %d cores\n", b - a, n }' \
    | tee -a "$out/table3.md"
if [ "$preset" != paper ]; then
  "$DRL_PYTHON" tools/drl_presets.py --paper "${PAPER_OUT:-results/ballpush}" --other "$out" \
      --name "$preset" | tee -a "$out/table3.md"
fi
echo
echo "== $out/table3.md"
cat "$out/table3.md"
echo
echo "Figures: $out/fig4.png $out/trajectories.png   logs: $out/*.lcmlog   policies: $out/policies/"
