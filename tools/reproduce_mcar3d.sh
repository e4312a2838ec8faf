#!/usr/bin/env bash
# The paper's 3-D mountain car comparison (Table 2, Fig. 3): CRL-5a, CRL-9a and DRL, 25 runs x
# 300 episodes each, into OUT/ (default results/mcar3d): one LCM log per scheme, each run's
# final policy under OUT/policies/, fig3.png and table2.md. Extra arguments go to drl-train
# (e.g. --preset textbook, --seed 2).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-results/mcar3d}
shift || true
bin=${DRL_BUILD:-$PWD/build}/bin
mkdir -p "$out"
start=$(date +%s.%N)
for scheme in drl crl5 crl9; do
  "$bin/drl-train" --problem mcar3d --scheme "$scheme" --log "$out/$scheme.lcmlog" \
      --policy-dir "$out/policies" "$@" | tee "$out/$scheme.summary.txt"
done
end=$(date +%s.%N)
python3 tools/drl_plot.py "$out/drl.lcmlog" "$out/crl5.lcmlog" "$out/crl9.lcmlog" \
    --png "$out/fig3.png" --table "$out/table2.md"
awk -v a="$start" -v b="$end" -v n="$(nproc)" \
    'BEGIN { printf "\nWall time of the three schemes (drl-train only): %.1f s on %d cores\n", b - a, n }' \
    | tee -a "$out/table2.md"
echo
echo "== $out/table2.md"
cat "$out/table2.md"
echo
echo "Figure: $out/fig3.png   logs: $out/*.lcmlog   policies: $out/policies/"
