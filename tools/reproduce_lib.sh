# Sourced by tools/reproduce_*.sh (source "$(dirname "$0")/reproduce_lib.sh", first thing after
# the script's repro_usage): their command line and their progress lines. Sourcing sets REPRO_PROG
# (the script's name, for messages) and REPRO_CALLER_PWD, and goes to the repository's root.
#
#   repro_parse DEFAULT_OUT "$@"   sets OUT (absolute, from the caller's folder), TRAIN_ARGS
#                                  (the options passed on to drl-train), REPRO_BIN (the build's
#                                  bin/: DRL_BUILD, default build/) and DRL_PYTHON (default the
#                                  project's .venv, made by `make deps`; stops if missing);
#                                  -h/--help prints the script's usage (the caller's
#                                  repro_usage, then the -h line) and exits 0
#   repro_check PROBLEM SCHEME [ARGS]  drl-train --dry-run with ARGS and TRAIN_ARGS: a bad
#                                  option stops the script (exit 2) before anything is written
#   repro_outdir DIR               creates DIR if missing, saying so
#   repro_stage TEXT               "[k/N] TEXT (elapsed ..., ETA about ...)" before each long
#                                  step (the ETA: the mean stage so far times the stages left);
#                                  set REPRO_STAGES=N first
#   repro_train DIR SUMMARY tee|quiet OPTIONS...
#                                  drl-train OPTIONS --out DIR, its summary into SUMMARY (tee:
#                                  also on stdout), unless DIR already holds that very
#                                  experiment (the id drl-train --dry-run gives: configuration
#                                  hash, seed, runs): complete, it is kept; killed part way, it
#                                  is finished (drl-train --resume, its finished runs kept).
#                                  Anything else in DIR is replaced. So a killed script, run
#                                  again, goes on where it stopped.

REPRO_PROG=$(basename "$0")
REPRO_CALLER_PWD=$PWD
cd "$(dirname "${BASH_SOURCE[0]}")/.."

repro_parse() {
  local default=$1; shift
  local a
  for a in "$@"; do
    case "$a" in -h|--help) repro_usage; printf '\n  -h, --help   this text\n'; exit 0 ;; esac
  done
  OUT=$default
  if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then OUT=$1; shift; fi
  TRAIN_ARGS=("$@")
  for a in "${TRAIN_ARGS[@]}"; do
    case "$a" in
      --problem|--problem=*|--scheme|--scheme=*|--log|--log=*|--policy-dir|--policy-dir=*|--out|--out=*|--overwrite)
        echo "$REPRO_PROG: ${a%%=*} is set by this script (see --help)" >&2; exit 2 ;;
      --dry-run) echo "$REPRO_PROG: --dry-run: see drl-train --dry-run" >&2; exit 2 ;;
    esac
  done
  case "$OUT" in /*) ;; *) OUT="$REPRO_CALLER_PWD/$OUT" ;; esac
  REPRO_BIN=${DRL_BUILD:-$PWD/build}/bin
  DRL_PYTHON=${DRL_PYTHON:-$PWD/.venv/bin/python}
  [ -x "$DRL_PYTHON" ] || {
    echo "$REPRO_PROG: no Python environment at $DRL_PYTHON: run 'make deps' first" >&2; exit 1; }
}

repro_check() {
  local problem=$1 scheme=$2
  shift 2
  "$REPRO_BIN/drl-train" --problem "$problem" --scheme "$scheme" --log "$OUT/$scheme.lcmlog" \
      --policy-dir "$OUT/policies" "$@" "${TRAIN_ARGS[@]}" --dry-run > /dev/null || {
    echo "$REPRO_PROG: the drl-train options above were refused; nothing was run" >&2; exit 2; }
}

repro_outdir() {
  if [ ! -d "$1" ]; then
    mkdir -p "$1"
    echo "$REPRO_PROG: created directory $1" >&2
  fi
}

REPRO_STAGE=0
REPRO_T0=$(date +%s)
repro_stage() {
  REPRO_STAGE=$((REPRO_STAGE + 1))
  local el=$(( $(date +%s) - REPRO_T0 )) eta=""
  # a rough ETA: the stages so far on average, times the stages left
  if [ "$REPRO_STAGE" -gt 1 ] && [ -n "${REPRO_STAGES:-}" ]; then
    local left=$(( el * (REPRO_STAGES - REPRO_STAGE + 1) / (REPRO_STAGE - 1) ))
    eta=$(printf ', ETA about %d min %02d s' $((left / 60)) $((left % 60)))
  fi
  printf '%s: [%d/%d] %s (elapsed %d min %02d s%s)\n' "$REPRO_PROG" "$REPRO_STAGE" \
      "${REPRO_STAGES:-?}" "$*" $((el / 60)) $((el % 60)) "$eta" >&2
}

# the value of a "key": "value" line of a drl-train manifest (cJSON's layout), or nothing
repro_manifest_field() {
  sed -n "s/^[[:space:]]*\"$2\":[[:space:]]*\"\([^\"]*\)\",\{0,1\}\$/\1/p" "$1" 2>/dev/null | head -n 1 || true
}

repro_train() {
  local dir=$1 summary=$2 mode=$3
  shift 3
  local want have status jobs=() prev=""
  want=$("$REPRO_BIN/drl-train" "$@" --out "$dir" --dry-run |
         sed -n 's/^  experiment \([^ ]*\) (configuration .*/\1/p')
  have=$(repro_manifest_field "$dir/manifest.json" experiment)
  status=$(repro_manifest_field "$dir/manifest.json" status)
  for a in "$@"; do
    [ "$prev" = --jobs ] && jobs=(--jobs "$a")
    case $a in --jobs=*) jobs=("$a") ;; esac
    prev=$a
  done
  local out=/dev/stdout
  [ "$mode" = tee ] || out=/dev/null
  if [ -n "$want" ] && [ "$want" = "$have" ] && [ "$status" = complete ]; then
    echo "$REPRO_PROG: $dir holds this experiment ($want), complete: kept" >&2
    [ -s "$summary" ] && cat "$summary" > "$out"
    return 0
  fi
  if [ -n "$want" ] && [ "$want" = "$have" ]; then
    echo "$REPRO_PROG: $dir holds this experiment ($want), $status: finishing it" >&2
    "$REPRO_BIN/drl-train" --resume "$dir" "${jobs[@]}" | tee "$summary" > "$out"
    return "${PIPESTATUS[0]}"
  fi
  "$REPRO_BIN/drl-train" "$@" --out "$dir" --overwrite | tee "$summary" > "$out"
  return "${PIPESTATUS[0]}"
}
