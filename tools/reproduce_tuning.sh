#!/usr/bin/env bash
# The authors' parameter tuning of the 3-D mountain car, repeated, and a model-based search
# beside it: for DRL, CRL-5a and CRL-9a a hill climb (drl-sweep hillclimb) from a deliberately
# bad start (alpha 0.5, lambda 0.8, epsilon 0.2) over the authors' grid (alpha 0.05..0.5 step
# 0.05, lambda 0.5..0.99 step 0.05, epsilon 0..0.3 step 0.02, in that order; each point the mean
# of TUNING_RUNS runs x 300 episodes, the final performance by the paper's index maximised), and
# a TPE study (drl-sweep optimize) over the same ranges from the same start. Then the point each
# climb ends at and the paper's Table 2 parameters as full 25-run experiments, and each study's
# best point against Table 2's on the study's fresh seeds, in OUT/tuning.md (and .json), with
# the cost. Into OUT/ (default results/tuning). Rerun to resume.
# Extra arguments go to drl-sweep (e.g. --backend slurm --partition short).
set -euo pipefail
usage() {
  cat << 'USAGE'
usage: tools/reproduce_tuning.sh [OUT] [DRL-SWEEP OPTIONS ...]

Hill-climbs DRL, CRL-5a and CRL-9a of the 3-D mountain car from alpha 0.5, lambda 0.8,
epsilon 0.2 (drl-sweep hillclimb), and searches the same ranges from the same start with
Optuna's TPE (drl-sweep optimize, into OUT/opt-SCHEME); then trains the point each climb
reached and the paper's Table 2 parameters as 25-run experiments, and Table 2's parameters
on each study's fresh seeds: OUT/tuning.md and OUT/tuning.json (default OUT
results/tuning). A rerun resumes. DRL-SWEEP OPTIONS (e.g. --backend slurm --partition P)
go to drl-sweep. Environment: TUNING_SEARCH ("hillclimb optimize"; either alone),
TUNING_TRIALS (200 trials a study), TUNING_PARALLEL (2 trials at a time),
TUNING_SAMPLER (tpe; cmaes or random), TUNING_VALIDATION_SEEDS ("2001 2002 2003 2004": a
study's best 3 points are trained on these first and the best there is its pick, reported on
seeds 1001-1004; "" for the search's own best; resuming a study wants the choice it
started with), TUNING_RUNS (25; the authors used 5), TUNING_EPISODES (300),
TUNING_PEAKS (2, the authors' probes at +-1 and +-2 steps; 4 reaches further: give another
OUT), TUNING_PAIRS (0, the authors' search; N: when a pass finds nothing, also every move of
two parameters at once by +-1 .. +-N steps; not the authors'), TUNING_SEEDS (1; e.g. "1 2":
each point pooled over those seeds' runs, less noise for twice the cost), TUNING_SCHEMES
(drl crl5 crl9), TUNING_FINAL_RUNS (25), TUNING_PRUNE ("": none; "K P": the studies score
each trial's first K runs and train the other runs only for the best P percent of trials (e.g. "5 50": about
half the studies' cost; a new OUT, since the spec changes), DRL_BUILD, DRL_PYTHON.
The final experiments use the seed after the climb's last one: runs the climb never saw.

  -h, --help   this text
USAGE
}
for a in "$@"; do case $a in -h|--help) usage; exit 0 ;; esac; done
case ${1:-} in
  -*) echo "reproduce_tuning.sh: unknown option '$1' (OUT comes first)" >&2; usage >&2; exit 2 ;;
esac
cd "$(dirname "$0")/.."
DRL_PYTHON=${DRL_PYTHON:-$PWD/.venv/bin/python}
[ -x "$DRL_PYTHON" ] || { echo "$0: no Python environment at $DRL_PYTHON: run 'make deps' first" >&2; exit 1; }
out=${1:-results/tuning}
shift || true
export DRL_BUILD=${DRL_BUILD:-$PWD/build}
runs=${TUNING_RUNS:-25}
episodes=${TUNING_EPISODES:-300}
peaks=${TUNING_PEAKS:-2}
pairs=${TUNING_PAIRS:-0}
seeds=${TUNING_SEEDS:-1}
schemes=${TUNING_SCHEMES:-drl crl5 crl9}
search=${TUNING_SEARCH:-hillclimb optimize}
trials=${TUNING_TRIALS:-200}
parallel=${TUNING_PARALLEL:-2}
sampler=${TUNING_SAMPLER:-tpe}
vseeds=${TUNING_VALIDATION_SEEDS-2001 2002 2003 2004}
prune=${TUNING_PRUNE:-}
case $prune in  # "" or two numbers with one space between
  *[!0-9\ .]*|*' '*' '*) prune_ok=0 ;;
  ''|*' '*) prune_ok=1 ;;
  *) prune_ok=0 ;;
esac
if [ "$prune_ok" = 0 ]; then
  echo "$0: TUNING_PRUNE: '$prune' is not \"RUNS PERCENT\" (e.g. \"5 50\")" >&2
  exit 2
fi
for s in $vseeds; do
  case $s in *[!0-9]*) echo "$0: TUNING_VALIDATION_SEEDS: '$s' is not a non-negative integer" >&2; exit 2 ;; esac
done
for k in $search; do
  case $k in hillclimb|optimize) ;; *) echo "$0: TUNING_SEARCH: '$k' is not hillclimb or optimize" >&2; exit 2 ;; esac
done
for v in "$trials" "$parallel"; do
  case $v in ''|*[!0-9]*|0) echo "$0: TUNING_TRIALS and TUNING_PARALLEL want positive integers, not '$v'" >&2; exit 2 ;; esac
done
for s in $seeds; do
  case $s in ''|*[!0-9]*) echo "$0: TUNING_SEEDS: '$s' is not a non-negative integer" >&2; exit 2 ;; esac
done
for scheme in $schemes; do
  case $scheme in drl|crl5|crl9) ;; *) echo "$0: TUNING_SCHEMES: '$scheme' is not one of drl crl5 crl9" >&2; exit 2 ;; esac
done
mkdir -p "$out"
# The authors' ranges and steps, and the bad start: name, start, step, min, max.
PARAMS="alpha 0.5 0.05 0.05 0.5
lambda 0.8 0.05 0.5 0.99
epsilon 0.2 0.02 0.0 0.3"
# params_toml hillclimb|optimize: the [[param]] entries of a spec (a grid with steps for the
# climb; the same ranges, continuous, from the same start for the study)
params_toml() {
  echo "$PARAMS" | while read -r name start step min max; do
    if [ "$1" = hillclimb ]; then
      printf '\n[[param]]\nname = "%s"\nstart = %s\nstep = %s\nmin = %s\nmax = %s\n' \
        "$name" "$start" "$step" "$min" "$max"
    else
      printf '\n[[param]]\nname = "%s"\nlow = %s\nhigh = %s\nstart = %s\n' \
        "$name" "$min" "$max" "$start"
    fi
  done
}
start=$(date +%s.%N)
case " $search " in *" hillclimb "*)
for scheme in $schemes; do
  cat > "$out/$scheme.toml" << SPEC
# written by tools/reproduce_tuning.sh
[hillclimb]
problem = "mcar3d"
scheme = "$scheme"
runs = $runs
episodes = $episodes
seed = ${seeds%% *}
seeds = [$(echo $seeds | sed 's/ /, /g')]
objective = "final_index"
peaks = $peaks
pairs = $pairs
SPEC
  params_toml hillclimb >> "$out/$scheme.toml"
  "$DRL_PYTHON" -m decrl.tools.sweep hillclimb "$out/$scheme.toml" --out "$out/$scheme" "$@"
done ;;
esac
climb_end=$(date +%s.%N)
case " $search " in *" optimize "*)
for scheme in $schemes; do
  cat > "$out/opt-$scheme.toml" << SPEC
# written by tools/reproduce_tuning.sh
[optimize]
problem = "mcar3d"
scheme = "$scheme"
runs = $runs
episodes = $episodes
seeds = [$(echo $seeds | sed 's/ /, /g')]
objective = "final_index"
trials = $trials
parallel = $parallel
sampler = "$sampler"
sampler_seed = 0
SPEC
  [ -n "$vseeds" ] && echo "validation_seeds = [$(echo $vseeds | sed 's/ /, /g')]" >> "$out/opt-$scheme.toml"
  [ -n "$prune" ] && printf 'pruner = "percentile"\nprune_runs = %s\nprune_keep = %s\n' \
    "${prune%% *}" "${prune#* }" >> "$out/opt-$scheme.toml"
  params_toml optimize >> "$out/opt-$scheme.toml"
  "$DRL_PYTHON" -m decrl.tools.sweep optimize "$out/opt-$scheme.toml" --out "$out/opt-$scheme" "$@"
done ;;
esac
opt_end=$(date +%s.%N)
secs() { awk -v a="$1" -v b="$2" 'BEGIN{print b-a}'; }
"$DRL_PYTHON" -m decrl.tools.tuning_report "$out" --runs "${TUNING_FINAL_RUNS:-25}" --episodes "$episodes" \
  --climb-seconds "$(secs "$start" "$climb_end")" --optimize-seconds "$(secs "$climb_end" "$opt_end")"
echo
cat "$out/tuning.md"
