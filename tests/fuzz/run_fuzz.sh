#!/usr/bin/env bash
# Runs the libFuzzer harnesses of tests/fuzz with corpora seeded from real policies (drl-polgen
# shapes exported by drl-export, and a trained mcar3d policy), each for SECONDS (or RUNS inputs
# when SECONDS is "runs=N"), and prints one line per harness: inputs executed, crashes (0 or the
# artifact libFuzzer stopped at), and the corpus size. Exit 1 if any harness crashed.
#   run_fuzz.sh BIN_DIR WORK_DIR SECONDS|runs=N
set -euo pipefail
BIN=$1 W=$2 LIMIT=$3
mkdir -p "$W/seeds"
cd "$W"
S=seeds
if [ ! -e $S/done ]; then
  for shape in tiny:1 tiny:2 drl-ballpush:3 crl-ballpush:4; do
    "$BIN/drl-polgen" "${shape%%:*}" "${shape##*:}" "$S/${shape%%:*}-${shape##*:}.qtab" > /dev/null
    "$BIN/drl-export" --grid 2 "$S/${shape%%:*}-${shape##*:}.qtab" "$S/${shape%%:*}-${shape##*:}.pol" > /dev/null
  done
  "$BIN/drl-train" --problem mcar3d --scheme crl5 --runs 1 --episodes 1 --quiet --out "$S/m" \
      > /dev/null 2>&1
  touch $S/done
fi
# The inputs' formats (see each harness): a flag byte before a policy; for the store a u16
# length, the policy, then ops (begin with the fix-up bit, 256-byte chunks, commit, reboot).
mkdir -p corpus/qeval_open corpus/store corpus/qtab
for p in $S/*.pol; do
  b=$(basename "$p" .pol)
  { printf '\x00'; cat "$p"; } > corpus/qeval_open/$b
  { printf '\x07'; cat "$p"; } > corpus/qeval_open/$b-fix
done
for p in $S/tiny-1.pol $S/tiny-2.pol; do
  b=$(basename "$p" .pol)
  L=$(stat -c %s "$p")
  {
    printf "\\x$(printf %02x $((L & 255)))\\x$(printf %02x $((L >> 8)))"
    cat "$p"
    printf '\x80'
    for _ in $(seq $(( (L + 255) / 256 ))); do printf '\x01\xff'; done
    printf '\x02\x04\x00'
    for _ in $(seq $(( (L + 255) / 256 ))); do printf '\x01\xff'; done
    printf '\x05\x01\x02\x04\x06\x10\x00\x01\x04'
  } > corpus/store/$b
done
for q in $S/*.qtab $S/m/policies/*.qtab; do
  { printf '\x00'; cat "$q"; } > corpus/qtab/$(basename "$q")
done
case $LIMIT in
  runs=*) flag=-runs=${LIMIT#runs=} ;;
  *) flag=-max_total_time=$LIMIT ;;
esac
bad=0
for h in qeval_open store qtab; do
  case $h in
    qeval_open) len=24000 ;; store) len=4096 ;; qtab) len=80000 ;;
  esac
  mkdir -p "art/$h"
  rc=0
  "$BIN/fuzz_$h" $flag -max_len=$len -seed=1 -print_final_stats=1 \
      -artifact_prefix="art/$h/" "corpus/$h" > "fuzz_$h.log" 2>&1 || rc=$?
  execs=$(grep -oE 'stat::number_of_executed_units: [0-9]+' "fuzz_$h.log" | grep -oE '[0-9]+$' || echo "?")
  crash=$(ls "art/$h" | head -1)
  printf 'fuzz_%-11s %12s execs  %s crashes  corpus %d\n' "$h" "$execs" \
      "$([ -n "$crash" ] && echo "1 ($W/art/$h/$crash)" || echo 0)" "$(ls "corpus/$h" | wc -l)"
  if [ $rc -ne 0 ] || [ -n "$crash" ]; then
    bad=1
    grep -E 'ERROR|runtime error|SUMMARY' "fuzz_$h.log" | head -5
  fi
done
exit $bad
