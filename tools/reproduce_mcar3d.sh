#!/usr/bin/env bash
# The paper's 3-D mountain car comparison (Table 2, Fig. 3): CRL-5a, CRL-9a and DRL, 25 runs x
# 300 episodes each, into OUT/ (default results/mcar3d): one experiment folder per scheme
# (OUT/<scheme>/: train.lcmlog, policies/, manifest.json), fig3.png (and .pdf), table2.md (and
# .json). Extra arguments go to drl-train
# (e.g. --preset textbook). Then the same experiment with MCAR3D_EXTRA_SEEDS (default 2 3 4)
# into OUT/seeds/, and their spread appended to table2.md: one 25-run mean is noisy, and a
# reader should see how noisy before comparing it with the paper; all seeds pooled into
# table2-pooled.md and profiles-pooled.png. `make reproduce-mcar3d SEEDS=24` runs seeds 1-24.
# Run again after a kill, it goes on where it stopped (repro_train: an experiment already there
# is kept when complete, finished when not).
set -euo pipefail
repro_usage() {
  cat <<'USAGE'
usage: tools/reproduce_mcar3d.sh [OUT] [DRL-TRAIN OPTIONS ...]

The 3-D mountain car experiment (Table 2, Fig. 3): DRL, CRL-5a and CRL-9a, 25 runs x 300
episodes each, into OUT (default results/mcar3d, created if missing): one LCM log per scheme,
policies/, fig3.png, table2.md; then the same with the seeds of MCAR3D_EXTRA_SEEDS (default
"2 3 4"; "" for none) into OUT/seeds/, their spread and all seeds pooled
(table2-pooled.md, profiles-pooled.png) appended to table2.md; profiles.png: the
performance profiles of the first experiment.

DRL-TRAIN OPTIONS go to every drl-train call (e.g. --preset textbook, --runs 5, --quiet);
they are checked (drl-train --dry-run) before anything runs. --problem, --scheme, --log and
--policy-dir are the script's own. Environment: DRL_BUILD (default build/), DRL_PYTHON
(default .venv/bin/python), MCAR3D_EXTRA_SEEDS. Killed and run again with the same
arguments, it keeps the experiments that finished and finishes the one it was in.
USAGE
}
source "$(dirname "$0")/reproduce_lib.sh"
repro_parse results/mcar3d "$@"
set -- "${TRAIN_ARGS[@]}"
repro_check mcar3d drl
extra_seeds=(${MCAR3D_EXTRA_SEEDS-2 3 4})
for seed in "${extra_seeds[@]}"; do
  [[ $seed =~ ^[0-9]{1,19}$ ]] || {
    echo "$REPRO_PROG: MCAR3D_EXTRA_SEEDS: '$seed' is not a seed (an integer in 0..2^63)" >&2; exit 2; }
done
REPRO_STAGES=$((3 * (1 + ${#extra_seeds[@]}) + 1))
repro_outdir "$OUT"
start=$(date +%s.%N)
for scheme in drl crl5 crl9; do
  repro_stage "drl-train mcar3d $scheme"
  repro_train "$OUT/$scheme" "$OUT/$scheme.summary.txt" tee --problem mcar3d --scheme "$scheme" \
      "$@"
done
end=$(date +%s.%N)
seed_dirs=("$OUT")
names=(--name "the experiment above")
for seed in "${extra_seeds[@]}"; do
  d="$OUT/seeds/seed$seed"
  mkdir -p "$d"
  for scheme in drl crl5 crl9; do
    repro_stage "drl-train mcar3d $scheme --seed $seed"
    repro_train "$d/$scheme" "$d/$scheme.summary.txt" quiet --problem mcar3d --scheme "$scheme" \
        "$@" --seed "$seed"
  done
  echo "seed $seed: done ($d)"
  seed_dirs+=("$d")
  names+=(--name "seed $seed")
done
repro_stage "plots and tables"
"$DRL_PYTHON" -m decrl.tools.plot "$OUT/drl" "$OUT/crl5" "$OUT/crl9" \
    --png "$OUT/fig3.png" --table "$OUT/table2.md" --profile "$OUT/profiles.png"
awk -v a="$start" -v b="$end" -v n="$(nproc)" \
    'BEGIN { printf "\nWall time of the three schemes (drl-train only): %.1f s on %d cores\n", b - a, n }' \
    | tee -a "$OUT/table2.md"
if [ ${#seed_dirs[@]} -gt 1 ]; then
  "$DRL_PYTHON" -m decrl.tools.seeds --table "$OUT/seeds.md" --png "$OUT/seeds.png" \
      "${names[@]}" "${seed_dirs[@]}"
  { echo; echo "## Spread over independent experiments of the same configuration, one per seed (drl-train --seed N)"; echo
    cat "$OUT/seeds.md"; } >> "$OUT/table2.md"
  # every seed's runs pooled into one row per scheme (IQM and P(DRL better) stratified by seed)
  pooled=()
  for d in "${seed_dirs[@]}"; do pooled+=("$d/drl" "$d/crl5" "$d/crl9"); done
  "$DRL_PYTHON" -m decrl.tools.plot "${pooled[@]}" --table "$OUT/table2-pooled.md" \
      --profile "$OUT/profiles-pooled.png"
  { echo; echo "## All ${#seed_dirs[@]} seeds pooled (table2-pooled.md)"; echo
    cat "$OUT/table2-pooled.md"; } >> "$OUT/table2.md"
fi
echo
echo "== $OUT/table2.md"
cat "$OUT/table2.md"
echo
echo "Figures: $OUT/fig3.png $OUT/seeds.png   experiments: $OUT/{drl,crl5,crl9}/ (train.lcmlog, policies/, manifest.json)"
