#!/usr/bin/env bash
# The paper's 3-D mountain car comparison (Table 2, Fig. 3): CRL-5a, CRL-9a and DRL, 25 runs x
# 300 episodes each, into OUT/ (default results/mcar3d): one experiment folder per scheme
# (OUT/<scheme>/: train.lcmlog, policies/, manifest.json), fig3.png (and .pdf), table2.md (and
# .json). Extra arguments go to drl-train
# (e.g. --preset textbook). Then the same experiment with MCAR3D_EXTRA_SEEDS (default 2 3 4)
# into OUT/seeds/, and their spread appended to table2.md: one 25-run mean is noisy, and a
# reader should see how noisy before comparing it with the paper.
set -euo pipefail
cd "$(dirname "$0")/.."
# Python tools run from the project's virtual environment (made by `make deps`).
DRL_PYTHON=${DRL_PYTHON:-$PWD/.venv/bin/python}
[ -x "$DRL_PYTHON" ] || { echo "$0: no Python environment at $DRL_PYTHON: run 'make deps' first" >&2; exit 1; }
out=${1:-results/mcar3d}
shift || true
bin=${DRL_BUILD:-$PWD/build}/bin
mkdir -p "$out"
start=$(date +%s.%N)
for scheme in drl crl5 crl9; do
  "$bin/drl-train" --problem mcar3d --scheme "$scheme" --out "$out/$scheme" --overwrite \
      "$@" | tee "$out/$scheme.summary.txt"
done
end=$(date +%s.%N)
seed_dirs=("$out")
names=(--name "the experiment above")
for seed in ${MCAR3D_EXTRA_SEEDS-2 3 4}; do
  d="$out/seeds/seed$seed"
  mkdir -p "$d"
  for scheme in drl crl5 crl9; do
    "$bin/drl-train" --problem mcar3d --scheme "$scheme" --out "$d/$scheme" --overwrite \
        --quiet "$@" --seed "$seed" > "$d/$scheme.summary.txt"
  done
  echo "seed $seed: done ($d)"
  seed_dirs+=("$d")
  names+=(--name "seed $seed")
done
"$DRL_PYTHON" tools/drl_plot.py "$out/drl" "$out/crl5" "$out/crl9" \
    --png "$out/fig3.png" --table "$out/table2.md"
awk -v a="$start" -v b="$end" -v n="$(nproc)" \
    'BEGIN { printf "\nWall time of the three schemes (drl-train only): %.1f s on %d cores\n", b - a, n }' \
    | tee -a "$out/table2.md"
if [ ${#seed_dirs[@]} -gt 1 ]; then
  "$DRL_PYTHON" tools/drl_seeds.py --table "$out/seeds.md" --png "$out/seeds.png" \
      "${names[@]}" "${seed_dirs[@]}"
  { echo; echo "## Spread over independent 25-run experiments (drl-train --seed N)"; echo
    cat "$out/seeds.md"; } >> "$out/table2.md"
fi
echo
echo "== $out/table2.md"
cat "$out/table2.md"
echo
echo "Figures: $out/fig3.png $out/seeds.png   experiments: $out/{drl,crl5,crl9}/ (train.lcmlog, policies/, manifest.json)"
