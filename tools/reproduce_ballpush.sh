#!/usr/bin/env bash
# The paper's ball-pushing comparison (Fig. 4, Table 3 sim column): DRL and CRL, 25 runs x 1000
# episodes each, then the best of each scheme's 25 final policies over 1000 new greedy episodes,
# and a random-policy baseline. Into OUT/ (default results/ballpush): one experiment folder per
# scheme (OUT/<scheme>/: train.lcmlog, policies/, manifest.json), the evaluation logs, fig4.png,
# table3.md (and .json), trajectories.png. The best of N is chosen among exactly the policies
# the experiment's manifest lists. Extra arguments go to drl-train.
# PRESET=authors (default paper) trains and evaluates with the authors' code conventions instead
# of the paper's text, and adds the paper preset's results (from PAPER_OUT, default
# results/ballpush) beside its own in table3.md.
set -euo pipefail
repro_usage() {
  cat <<'USAGE'
usage: tools/reproduce_ballpush.sh [OUT] [DRL-TRAIN OPTIONS ...]

The ball-pushing experiment (Fig. 4, Table 3 simulated column): DRL and CRL, 25 runs x 1000
episodes each; the best of each scheme's final policies over 1000 new greedy episodes; a
random-policy baseline. Into OUT (default results/ballpush, created if missing): training and
evaluation LCM logs, one experiment folder per scheme, fig4.png, table3.md, trajectories.png.

DRL-TRAIN OPTIONS go to both drl-train calls (e.g. --runs 5 --episodes 200, --noise off,
--quiet); they are checked (drl-train --dry-run) before anything runs. --problem, --scheme,
--out, --overwrite, --log and --policy-dir are the script's own. Environment: DRL_BUILD (default build/),
DRL_PYTHON (default .venv/bin/python). Killed and run again with the same arguments, it keeps
the experiments that finished and finishes the one it was in.
USAGE
}
source "$(dirname "$0")/reproduce_lib.sh"
repro_parse results/ballpush "$@"
set -- "${TRAIN_ARGS[@]}"
preset=${PRESET:-paper}
repro_check ballpush drl --preset "$preset"
REPRO_STAGES=7
repro_outdir "$OUT"
start=$(date +%s.%N)
for scheme in drl crl; do
  repro_stage "drl-train ballpush $scheme"
  repro_train "$OUT/$scheme" "$OUT/$scheme.summary.txt" tee --problem ballpush \
      --scheme "$scheme" --preset "$preset" "$@"
done
train_end=$(date +%s.%N)
for scheme in drl crl; do
  repro_stage "drl-eval ballpush $scheme: best of the runs, then a random policy"
  "$REPRO_BIN/drl-eval" --problem ballpush --preset "$preset" --log "$OUT/eval-$scheme.lcmlog" \
      --summary "$OUT/eval-$scheme.txt" --experiment "$OUT/$scheme" \
      2> "$OUT/eval-$scheme.select.txt"
  "$REPRO_BIN/drl-eval" --problem ballpush --preset "$preset" --random "$scheme" \
      --log "$OUT/eval-random-$scheme.lcmlog" --summary "$OUT/eval-random-$scheme.txt"
done
repro_stage "plots and tables"
"$DRL_PYTHON" -m decrl.tools.plot "$OUT/drl" "$OUT/crl" \
    --eval "$OUT"/eval-drl.lcmlog "$OUT"/eval-crl.lcmlog "$OUT"/eval-random-drl.lcmlog \
           "$OUT"/eval-random-crl.lcmlog \
    --png "$OUT/fig4.png" --table "$OUT/table3.md"
field=()
[ "$preset" = authors ] && field=(--field 0.8 0.8) # problem_ballpush.c's authors field
"$DRL_PYTHON" -m decrl.tools.trajectories "$OUT/eval-drl.lcmlog" "$OUT/eval-crl.lcmlog" \
    "${field[@]}" --png "$OUT/trajectories.png"
awk -v a="$start" -v b="$train_end" -v n="$(nproc)" \
    'BEGIN { printf "\nWall time of training both schemes (drl-train only): %.1f s on %d cores\n", b - a, n }' \
    | tee -a "$OUT/table3.md"
if [ "$preset" != paper ]; then
  "$DRL_PYTHON" -m decrl.tools.presets --paper "${PAPER_OUT:-results/ballpush}" --other "$OUT" \
      --name "$preset" | tee -a "$OUT/table3.md"
fi
echo
echo "== $OUT/table3.md"
cat "$OUT/table3.md"
echo
echo "Figures: $OUT/fig4.png $OUT/trajectories.png   experiments: $OUT/{drl,crl}/ (train.lcmlog, policies/, manifest.json)"
