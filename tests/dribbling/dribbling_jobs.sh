#!/usr/bin/env bash
# drl-train on dribbling with three DRL-Lenient agents (and DRL-CA): the policies are the same
# bit for bit with --jobs 1 and --jobs 2; crl17 is refused with its memory bill (exit 2).
#   dribbling_jobs.sh BIN_DIR WORK_DIR
set -euo pipefail
BIN=$1 W=$2
rm -rf "$W"
mkdir -p "$W"
for scheme in drl-lenient drl-ca; do
  for j in 1 2; do
    "$BIN/drl-train" --problem dribbling --scheme "$scheme" --runs 3 --episodes 15 --jobs $j \
        --quiet --log "$W/$scheme-j$j.lcmlog" --policy-dir "$W/$scheme-j$j" > "$W/$scheme-j$j.txt"
  done
  for r in 00 01 02; do
    cmp "$W/$scheme-j1/$scheme-run$r.qtab" "$W/$scheme-j2/$scheme-run$r.qtab"
  done
  grep -q 'Q memory cells: 53703' "$W/$scheme-j1.txt"
done
set +e
"$BIN/drl-train" --problem dribbling --scheme crl17 --log "$W/x.lcmlog" 2> "$W/crl17.err"
rc=$?
set -e
[ $rc -eq 2 ] || { echo "crl17: exit $rc, expected 2"; exit 1; }
grep -q '5173389 Q cells' "$W/crl17.err"
echo "dribbling_jobs OK"
