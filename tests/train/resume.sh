#!/usr/bin/env bash
# drl-train --resume: a training ended by SIGINT (manifest "interrupted") or by SIGKILL (left
# "running", its log cut inside a record) is finished from its finished runs, and its log
# records (less the measured wall times and stamps), policies, per-run results and summary
# equal an uninterrupted training's. A second writer on a folder in use is refused at once
# (a new training, --overwrite and --resume alike), and so are --resume of a complete
# experiment and --resume with an option that changes what is learned.
#   resume.sh BIN_DIR TEST_BIN_DIR WORK_DIR
set -euo pipefail
BIN=$1 TBIN=$2 W=$3
rm -rf "$W"
mkdir -p "$W"
cd "$W"
TRAIN=("$BIN/drl-train" --problem mcar3d --scheme drl --runs 4 --episodes 10 --max-steps 1000 --seed 7 --quiet)
fail() { echo "FAIL: $*"; exit 1; }
status() { grep -oE '"status":[[:space:]]*"[a-z]+"' "$1/manifest.json" | grep -oE '[a-z]+"$' | tr -d '"'; }
runs_done() { grep -oE '"runs_done":[[:space:]]*[0-9]+' "$1/manifest.json" 2>/dev/null | grep -oE '[0-9]+$' || echo 0; }
# Waits until the training in folder $1 has recorded at least $2 runs.
wait_runs() {
  for _ in $(seq 600); do
    [ "$(runs_done "$1")" -ge "$2" ] && return 0
    sleep 0.05
  done
  fail "$1: $2 run(s) not recorded in 30 s"
}
# Everything of experiment $1 that must equal the uninterrupted one's.
same_as_ref() {
  "$TBIN/log_records" "$1/train.lcmlog" > "$1.records"
  diff -q ref.records "$1.records" > /dev/null || fail "$1: log records differ from ref"
  for r in 00 01 02 03; do
    cmp -s ref/policies/drl-run$r.qtab "$1/policies/drl-run$r.qtab" || fail "$1: run $r policy differs"
  done
  for key in final_index final_joint env_steps run_seed; do
    [ "$(grep -E "\"$key\"" ref/manifest.json)" = "$(grep -E "\"$key\"" "$1/manifest.json")" ] ||
      fail "$1: manifest $key differ"
  done
  grep -E 'final performance|time to threshold' ref.out > ref.sum
  grep -E 'final performance|time to threshold' "$1.out" > "$1.sum"
  cmp -s ref.sum "$1.sum" || fail "$1: summary differs"
  [ "$(status "$1")" = complete ] || fail "$1: status $(status "$1") after resume"
  ls -A "$1/policies" | grep -qv '\.qtab$' && fail "$1: leftovers in policies: $(ls -A "$1/policies")"
  return 0
}

"${TRAIN[@]}" --jobs 1 --out ref > ref.out
"$TBIN/log_records" ref/train.lcmlog > ref.records
[ "$(wc -l < ref.records)" -eq $((4 * 10 + 4)) ] || fail "ref: $(wc -l < ref.records) records"

# SIGINT after a run or two: "interrupted", exit 130, the finished runs kept.
"${TRAIN[@]}" --jobs 1 --out int > /dev/null 2> int.err &
pid=$!
wait_runs int 1
kill -INT $pid
rc=0; wait $pid || rc=$?
[ $rc -eq 130 ] || fail "SIGINT: exit $rc, expected 130"
[ "$(status int)" = interrupted ] || fail "SIGINT: status $(status int)"
kept=$(runs_done int)
[ "$kept" -ge 1 ] && [ "$kept" -lt 4 ] || fail "SIGINT: $kept runs recorded"
grep -q "drl-train --resume int finishes the experiment" int.err || fail "SIGINT: no hint: $(cat int.err)"
"$BIN/drl-train" --resume int --jobs 2 > int.out 2> int.err2 || fail "resume int: $(cat int.err2)"
grep -q "resuming int: $kept of 4 runs kept" int.err2 || fail "resume int: $(cat int.err2)"
grep -q "cut" int.err2 && fail "resume int: cut something of a log that agreed: $(cat int.err2)"
same_as_ref int

# SIGKILL: left "running"; a torn record at the log's end (the kill landed inside a write)
# and a temporary policy file are cleaned up by the resume.
"${TRAIN[@]}" --jobs 2 --out kill > /dev/null 2>&1 &
pid=$!
wait_runs kill 2
kill -KILL $pid
wait $pid || true
[ "$(status kill)" = running ] || fail "SIGKILL: status $(status kill)"
head -c 37 ref/train.lcmlog >> kill/train.lcmlog
: > kill/policies/.drl-run03.qtab.Ab12Cd
size=$(stat -c %s kill/train.lcmlog)
"$BIN/drl-train" --resume kill --quiet > kill.out 2> kill.err || fail "resume kill: $(cat kill.err)"
# The cut is reported: where, how much, and what it was (the 37 torn bytes at least).
grep -qE "^drl-train: --resume: kill/train.lcmlog: cut [0-9]+ bytes at offset [0-9]+ \(.*37 bytes of a record cut short\)$" kill.err ||
  fail "resume kill: no report of the cut tail: $(cat kill.err)"
off=$(grep -oE 'at offset [0-9]+' kill.err | grep -oE '[0-9]+$')
cut=$(grep -oE 'cut [0-9]+ bytes' kill.err | grep -oE '[0-9]+')
[ $((off + cut)) -eq "$size" ] || fail "resume kill: offset $off + $cut bytes is not the log's $size"
same_as_ref kill

# A second writer while one trains: refused at once, the first unharmed; then SIGTERM.
"${TRAIN[@]}" --jobs 1 --out busy > /dev/null 2>&1 &
pid=$!
wait_runs busy 1
for second in "--out busy" "--out busy --overwrite" "--resume busy"; do
  rc=0
  if [ "${second%% *}" = --resume ]; then
    timeout 10 "$BIN/drl-train" $second > /dev/null 2> second.err || rc=$?
  else
    timeout 10 "${TRAIN[@]}" $second > /dev/null 2> second.err || rc=$?
  fi
  [ $rc -eq 2 ] || fail "second writer ($second): exit $rc, expected 2"
  grep -q "another drl-train is writing the experiment in busy" second.err ||
    fail "second writer ($second): $(cat second.err)"
done
kill -TERM $pid
rc=0; wait $pid || rc=$?
[ $rc -eq 143 ] || fail "SIGTERM: exit $rc, expected 143"
[ "$(status busy)" = interrupted ] || fail "SIGTERM: status $(status busy)"
# A log cut inside its first run, under a manifest that lists finished runs: refused, with
# how many records were read and where reading stopped; nothing is changed.
cp -r busy short
truncate -s 100 short/train.lcmlog
rc=0; "$BIN/drl-train" --resume short > /dev/null 2> short.err || rc=$?
[ $rc -eq 1 ] || fail "short log: exit $rc, expected 1"
grep -qE "short/train.lcmlog does not match its manifest: it holds 0 whole run\(s\), the manifest lists [1-3] \([0-9]+ readable records, then an unreadable or cut-short record at offset [0-9]+\)" short.err ||
  fail "short log: $(cat short.err)"
[ "$(stat -c %s short/train.lcmlog)" -eq 100 ] || fail "short log: changed"
[ "$(status short)" = interrupted ] || fail "short log: manifest changed"
"$BIN/drl-train" --resume busy --quiet > busy.out 2> busy.err || fail "resume busy: $(cat busy.err)"
same_as_ref busy

# Refusals: a complete experiment, an option that would change the training, no manifest.
expect_refusal() {
  local what=$1 msg=$2; shift 2
  rc=0; "$@" > /dev/null 2> refusal.err || rc=$?
  [ $rc -eq 2 ] || fail "$what: exit $rc, expected 2"
  grep -qF -- "$msg" refusal.err || fail "$what: $(cat refusal.err)"
}
expect_refusal complete "the experiment is complete" "$BIN/drl-train" --resume ref
expect_refusal alpha "--alpha does not go with it" "$BIN/drl-train" --resume int --alpha 0.5
expect_refusal problem "--problem does not go with it" "$BIN/drl-train" --resume int --problem mcar3d
mkdir empty
expect_refusal empty "no manifest.json there" "$BIN/drl-train" --resume empty
expect_refusal missing "no such experiment folder" "$BIN/drl-train" --resume nowhere
echo "resume OK (kept after SIGINT: $kept)"
