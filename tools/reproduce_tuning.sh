#!/usr/bin/env bash
# The authors' parameter tuning of the 3-D mountain car, repeated: for DRL, CRL-5a and CRL-9a a
# hill climb (drl-sweep hillclimb) from a deliberately bad start (alpha 0.5, lambda 0.8,
# epsilon 0.2) over the authors' grid (alpha 0.05..0.5 step 0.05, lambda 0.5..0.99 step 0.05,
# epsilon 0..0.3 step 0.02, in that order; each point the mean of TUNING_RUNS runs x 300
# episodes, the final performance by the paper's index maximised). Then the point it ends at and
# the paper's Table 2 parameters, each as a full 25-run experiment, side by side in
# OUT/tuning.md (and .json), with the cost. Into OUT/ (default results/tuning). Rerun to resume.
# Extra arguments go to drl-sweep (e.g. --backend slurm --partition short).
set -euo pipefail
usage() {
  cat << 'USAGE'
usage: tools/reproduce_tuning.sh [OUT] [DRL-SWEEP OPTIONS ...]

Hill-climbs DRL, CRL-5a and CRL-9a of the 3-D mountain car from alpha 0.5, lambda 0.8,
epsilon 0.2 (drl-sweep hillclimb), then trains the point each climb reached and the
paper's Table 2 parameters as 25-run experiments: OUT/tuning.md and OUT/tuning.json (default
OUT results/tuning). A rerun resumes. DRL-SWEEP OPTIONS (e.g. --backend slurm --partition P)
go to drl-sweep. Environment: TUNING_RUNS (25; the authors used 5), TUNING_EPISODES (300),
TUNING_PEAKS (2, the authors' probes at +-1 and +-2 steps; 4 reaches further: give another
OUT), TUNING_PAIRS (0, the authors' search; N: when a pass finds nothing, also every move of
two parameters at once by +-1 .. +-N steps; not the authors'), TUNING_SEEDS (1; e.g. "1 2":
each point pooled over those seeds' runs, less noise for twice the cost), TUNING_SCHEMES
(drl crl5 crl9), TUNING_FINAL_RUNS (25), DRL_BUILD, DRL_PYTHON.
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
for s in $seeds; do
  case $s in ''|*[!0-9]*) echo "$0: TUNING_SEEDS: '$s' is not a non-negative integer" >&2; exit 2 ;; esac
done
for scheme in $schemes; do
  case $scheme in drl|crl5|crl9) ;; *) echo "$0: TUNING_SCHEMES: '$scheme' is not one of drl crl5 crl9" >&2; exit 2 ;; esac
done
mkdir -p "$out"
start=$(date +%s.%N)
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

[[param]]
name = "alpha"
start = 0.5
step = 0.05
min = 0.05
max = 0.5

[[param]]
name = "lambda"
start = 0.8
step = 0.05
min = 0.5
max = 0.99

[[param]]
name = "epsilon"
start = 0.2
step = 0.02
min = 0.0
max = 0.3
SPEC
  "$DRL_PYTHON" -m decrl.tools.sweep hillclimb "$out/$scheme.toml" --out "$out/$scheme" "$@"
done
climb_end=$(date +%s.%N)
"$DRL_PYTHON" -m decrl.tools.tuning_report "$out" --runs "${TUNING_FINAL_RUNS:-25}" --episodes "$episodes" --climb-seconds "$(awk -v a="$start" -v b="$climb_end" 'BEGIN{print b-a}')"
echo
cat "$out/tuning.md"
