#!/usr/bin/env bash
# Beyond the paper: the coordinated DRL schemes (DRL-CA in both forms, DRL-Lenient) beside
# DRL-Independent and CRL on the 3-D mountain car (25 runs x 300 episodes, seeds COORD_SEEDS,
# default 1 2 3 4) and on ball-pushing (25 runs x 1000 episodes, seeds COORD_PUSH_SEEDS,
# default 1 2 3 4; each scheme's best policy over 1000 greedy episodes), and ball-dribbling
# (COORD_DRIB_RUNS x COORD_DRIB_EPISODES, default 10 x 1000, seed 1). COORD_PUSH_SCHEMES and
# COORD_DRIB_SCHEMES pick the schemes of those two. COORD_PARTS (default
# "mcar3d ballpush dribbling") picks the parts, so that they can run side by side. Into OUT/
# (default results/coordination): mcar3d/seedN/, ballpush/seedN/, dribbling/seed1/, each with one
# experiment folder per variant (NAME/: train.lcmlog, policies/, manifest.json), the evaluations
# (eval-NAME.lcmlog: the best of exactly the policies the manifest lists), figures and
# coordination.md (per-seed numbers, means, Wilson intervals). An experiment folder that holds
# the very experiment asked for (the same drl-train id: configuration, seed, runs) is kept when
# complete and finished when killed part way (drl-train --resume), so a killed reproduction
# resumes where it stopped. Extra arguments go to every drl-train call.
#
# 3-D mountain car variants (name: scheme and options):
#   drl, crl5                     DRL-Independent and CRL-5a, the paper's
#   drl-ca-boltzmann              DRL-CA (decreasing) with the authors' CA probabilities (a
#                                 separate Boltzmann draw at temperature 1)
#   drl-ca-inc                    DRL-CA (increasing), policy probabilities
#   drl-ca-inc-boltzmann          the same with the authors' probabilities, on
#                                 COORD_EXTRA_SEEDS (default 1)
#   drl-lenient                   DRL-Lenient
#   drl-ca                        DRL-CA (decreasing) with policy probabilities: under
#                                 epsilon-greedy sigma is about epsilon while both agents act
#                                 greedily, so it barely learns and each run runs into the
#                                 give-up guard; it costs 10+ minutes a seed, so it runs only on
#                                 COORD_CA_POLICY_SEEDS (default 1)
set -euo pipefail
repro_usage() {
  cat <<'USAGE'
usage: tools/reproduce_coordination.sh [OUT] [DRL-TRAIN OPTIONS ...]

DRL-CA (both forms) and DRL-Lenient beside DRL-Independent and CRL on the 3-D mountain car
(seeds COORD_SEEDS, default "1 2 3 4"), ball-pushing (COORD_PUSH_SEEDS, default "1 2 3 4") and
ball-dribbling (COORD_DRIB_RUNS x COORD_DRIB_EPISODES, default 10 x 1000), into OUT (default
results/coordination): one experiment folder per variant (log, policies, manifest.json), the
evaluations, curves.png per problem, coordination.md. Experiments already done (their manifest
says complete) are not run again. COORD_PARTS picks the parts
("mcar3d ballpush dribbling"); COORD_PUSH_SCHEMES, COORD_DRIB_SCHEMES, COORD_EXTRA_SEEDS and
COORD_CA_POLICY_SEEDS the rest (see the script's header).

DRL-TRAIN OPTIONS go to every drl-train call; they are checked (drl-train --dry-run) before
anything runs. --problem, --scheme, --log and --policy-dir are the script's own. Environment:
DRL_BUILD (default build/), DRL_PYTHON (default .venv/bin/python).
USAGE
}
source "$(dirname "$0")/reproduce_lib.sh"
repro_parse results/coordination "$@"
set -- "${TRAIN_ARGS[@]}"
repro_check mcar3d drl-lenient
mkdir -p "$OUT"

# train NAME DIR PROBLEM SCHEME [drl-train options...]: experiment DIR/NAME, unless done
# (repro_train: kept if complete, finished if killed part way).
train() {
  local name=$1 d=$2 problem=$3 scheme=$4
  shift 4
  mkdir -p "$d"
  echo "$REPRO_PROG: drl-train $problem $scheme into $d/$name" >&2
  repro_train "$d/$name" "$d/$name.summary.txt" quiet --problem "$problem" --scheme "$scheme" \
      --quiet "$@"
}

# evaluate PROBLEM DIR NAME: the best of experiment DIR/NAME's policies, unless done.
evaluate() {
  local problem=$1 d=$2 name=$3
  [ -s "$d/eval-$name.txt" ] && [ "$d/eval-$name.txt" -nt "$d/$name/manifest.json" ] && return 0
  "$REPRO_BIN/drl-eval" --problem "$problem" --log "$d/eval-$name.lcmlog" \
      --summary "$d/eval-$name.txt" --experiment "$d/$name" 2> "$d/eval-$name.select.txt"
}

parts=" ${COORD_PARTS-mcar3d ballpush dribbling} "
[[ $parts == *" mcar3d "* ]] && for seed in ${COORD_SEEDS-1 2 3 4}; do
  d="$OUT/mcar3d/seed$seed"
  train drl "$d" mcar3d drl --seed "$seed" "$@"
  train crl5 "$d" mcar3d crl5 --seed "$seed" "$@"
  train drl-lenient "$d" mcar3d drl-lenient --seed "$seed" "$@"
  train drl-ca-inc "$d" mcar3d drl-ca-inc --seed "$seed" "$@"
  train drl-ca-boltzmann "$d" mcar3d drl-ca --ca-prob boltzmann --seed "$seed" "$@"
  echo "mcar3d seed $seed: done ($d)"
done
[[ $parts == *" mcar3d "* ]] && for seed in ${COORD_EXTRA_SEEDS-1}; do
  train drl-ca-inc-boltzmann "$OUT/mcar3d/seed$seed" mcar3d drl-ca-inc --ca-prob boltzmann \
      --seed "$seed" "$@"
done
[[ $parts == *" mcar3d "* ]] && for seed in ${COORD_CA_POLICY_SEEDS-1}; do
  train drl-ca "$OUT/mcar3d/seed$seed" mcar3d drl-ca --seed "$seed" "$@"
done
[[ $parts == *" ballpush "* ]] && for seed in ${COORD_PUSH_SEEDS-1 2 3 4}; do
  d="$OUT/ballpush/seed$seed"
  for scheme in ${COORD_PUSH_SCHEMES-drl drl-ca drl-lenient drl-ca-inc crl}; do
    train "$scheme" "$d" ballpush "$scheme" --seed "$seed" "$@"
    evaluate ballpush "$d" "$scheme"
  done
  echo "ballpush seed $seed: done ($d)"
done
runs=${COORD_DRIB_RUNS-10}
if [[ $parts == *" dribbling "* ]]; then
  d="$OUT/dribbling/seed1"
  for scheme in ${COORD_DRIB_SCHEMES-drl drl-lenient drl-ca crl5}; do
    train "$scheme" "$d" dribbling "$scheme" --runs "$runs" \
        --episodes "${COORD_DRIB_EPISODES-1000}" "$@"
    evaluate dribbling "$d" "$scheme"
  done
  [ -s "$d/eval-random.txt" ] || "$REPRO_BIN/drl-eval" --problem dribbling --random drl \
      --log "$d/eval-random.lcmlog" --summary "$d/eval-random.txt"
  echo "dribbling: done ($d)"
fi
"$DRL_PYTHON" -m decrl.tools.coord "$OUT" --table "$OUT/coordination.md"
for d in "$OUT"/mcar3d/seed1 "$OUT"/ballpush/seed1 "$OUT"/dribbling/seed1; do
  [ -d "$d" ] || continue
  logs=()
  # One curve per scheme name: on the mountain car DRL-CA is drawn in the authors' reading
  # (drl-ca-boltzmann; drl-ca with policy probabilities sits at -5000), DRL-CA-Inc in ours.
  for f in "$d"/*/train.lcmlog; do
    [ -e "$f" ] || continue
    case $f in
      *-inc-boltzmann/*) ;;
      */mcar3d/*/drl-ca/train.lcmlog) [ -e "$d/drl-ca-boltzmann/train.lcmlog" ] || logs+=("$f") ;;
      *) logs+=("$f") ;;
    esac
  done
  "$DRL_PYTHON" -m decrl.tools.plot "${logs[@]}" --png "$d/curves.png"
done
evals=()
for f in "$OUT"/dribbling/seed1/eval-*.lcmlog; do
  [ -e "$f" ] && [ "$(basename "$f")" != eval-random.lcmlog ] && evals+=("$f")
done
[ ${#evals[@]} -eq 0 ] || "$DRL_PYTHON" -m decrl.tools.trajectories "${evals[@]}" --episodes 4 \
    --png "$OUT/dribbling/seed1/trajectories.png"
echo
echo "== $OUT/coordination.md"
cat "$OUT/coordination.md"
