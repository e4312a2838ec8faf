#!/usr/bin/env bash
# End-to-end smoke test of the HIL loop: drl-field, drl-track, drl-link and the robot emulator
# over udpm:// in a private network namespace, 1 start pose x 1 trial with a synthetic policy.
# Then the same run stopped by SIGTERM half-way. After each, no process drl-hil started may be
# left: none of its session (drl-hil runs as a session of its own here, so every process it
# starts, and theirs, carries that session id) and none of the pids it recorded (logs/pids.txt).
# Exit 77 (CTest: skipped) when no network namespace can be made here.
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/../lib/procs.sh"
BIN="$1"
T=$(mktemp -d)
procs_on_exit 'rm -rf "$T"'
if ! unshare --net true 2>/dev/null && ! unshare --net --map-root-user true 2>/dev/null; then
  echo "SKIP: unshare --net is not permitted here; the HIL smoke test needs a private network namespace"
  exit 77
fi
"$BIN/drl-polgen" drl-ballpush 11 "$T/p.qtab" >/dev/null

# hil OUT: drl-hil in the background as a session of its own; $HIL is its pid and session id,
# $JOB the background job (setsid -w) that ends with drl-hil's status
hil() {
  rm -f "$T/sid"
  setsid -w bash -c 'echo $$ > "$0.tmp" && mv "$0.tmp" "$0" && exec "$@"' "$T/sid" \
    "$BIN/drl-hil" --drl "$T/p.qtab" --firmware emu --out "$1" --poses 0 --trials 1 \
    --trial-s 6 --stale 0.25 --no-plot &
  JOB=$!
  procs_add "$JOB"
  for _ in $(seq 200); do [ -s "$T/sid" ] && break; sleep 0.05; done
  HIL=$(cat "$T/sid")
  procs_add "$HIL"
}

# finish SECS: waits for drl-hil, SIGTERM after SECS; $rc its exit status
finish() {
  local i
  for ((i = 0; i < $1 * 10; i++)); do procs_running "$HIL" || break; sleep 0.1; done
  procs_running "$HIL" && { echo "drl-hil over $1 s: SIGTERM"; kill -TERM "$HIL"; }
  rc=0
  wait "$JOB" || rc=$?
  procs_forget "$JOB"
  procs_forget "$HIL"
}

# left OUT: fails if a process of drl-hil's session, or one of the pids it recorded, still runs
left() {
  local out=$1 pid name n=0 i
  for i in $(seq 20); do  # a child that has just been waited for may take a moment to vanish
    n=$(ps -e -o sid=,pid=,args= | awk -v s="$HIL" '$1 == s' | wc -l)
    [ "$n" -eq 0 ] && break
    sleep 0.1
  done
  if [ "$n" -ne 0 ]; then
    echo "FAIL: processes of drl-hil's session left:"; ps -e -o sid=,pid=,args= | awk -v s="$HIL" '$1 == s'
    return 1
  fi
  test -s "$out/logs/pids.txt" || { echo "FAIL: drl-hil recorded no pids"; return 1; }
  while read -r pid name; do
    if [ -d "/proc/$pid" ] && tr '\0' ' ' < "/proc/$pid/cmdline" | grep -q -- "$name\|drl-\|lcm-logger"; then
      echo "FAIL: $name (pid $pid) still runs: $(tr '\0' ' ' < "/proc/$pid/cmdline")"; return 1
    fi
  done < "$out/logs/pids.txt"
  # the helpers drl-hil must have started, each recorded
  for name in lcm-logger firmware-drl track-drl link-drl field-drl; do
    grep -q " $name\$" "$out/logs/pids.txt" || { echo "FAIL: $name not in pids.txt"; return 1; }
  done
  echo "nothing left of $(wc -l < "$out/logs/pids.txt") helpers"
}

hil "$T/out"
finish 90
[ $rc -eq 77 ] && { echo "SKIP: drl-hil could not make a network namespace"; exit 77; }
[ $rc -eq 0 ] || { echo "drl-hil failed ($rc)"; cat "$T"/out/logs/*.err 2>/dev/null; exit 1; }
test -s "$T/out/table3-real.md"
test -s "$T/out/hil.lcmlog"
n=$(tail -n +2 "$T/out/trials-drl.csv" | wc -l)
[ "$n" -eq 1 ] || { echo "expected 1 trial, got $n"; exit 1; }
# the link decided and the firmware answered, without errors
grep -E "decisions [1-9][0-9]*," "$T/out/logs/link-drl.err"
grep -E "replies [1-9][0-9]* \(missing [0-9]+, bad 0\)" "$T/out/logs/link-drl.err"
grep -E "malformed 0" "$T/out/logs/link-drl.err"
# every helper's command line is in logs/commands.txt, drl-link's with the --stale given
grep -E "^link-drl: .*/drl-link .*--stale 0\.25( |$)" "$T/out/logs/commands.txt" ||
  { echo "FAIL: drl-link without --stale 0.25:"; cat "$T/out/logs/commands.txt"; exit 1; }
for name in firmware-drl track-drl field-drl; do
  grep -q "^$name: " "$T/out/logs/commands.txt" || { echo "FAIL: $name not in commands.txt"; exit 1; }
done
# the firmware's wheel commands reached the field
grep -E "[1-9][0-9]* wheel lines" "$T/out/logs/field-drl.err"
# the field's pace: its simulated time is its frames at 30 per second, the ratio to the wall
# time it names is the one it prints, and it never runs ahead of the wall clock
awk '/ frames \(/ && / of real time\)/ {
       for (i = 1; i <= NF; i++) {
         if ($(i + 1) == "frames") f = $i
         if ($(i + 1) == "s" && $(i + 2) == "simulated") s = $i
         if ($(i + 1) == "s" && $(i + 2) == "of" && $(i + 3) == "wall") w = $i
         if ($(i + 1) == "of" && $(i + 2) == "real") r = substr($i, 2)
       }
       ok = f > 0 && w > 0 && (s - f / 30) ^ 2 < 0.01 ^ 2 && (r - s / w) ^ 2 < 0.01 ^ 2 && r <= 1.01
     }
     END { if (!ok) { print "FAIL: pace " s " s in " w " s (" r ") for " f " frames"; exit 1 } }' \
  "$T/out/logs/field-drl.err"
left "$T/out"

# SIGTERM while the loop runs (drl-field started): everything ends, exit 1
hil "$T/term"
for _ in $(seq 600); do grep -q " field-drl$" "$T/term/logs/pids.txt" 2>/dev/null && break; sleep 0.05; done
grep -q " field-drl$" "$T/term/logs/pids.txt" || { echo "FAIL: drl-field never started"; exit 1; }
sleep 1
kill -TERM "$HIL"
finish 30
[ $rc -eq 1 ] || { echo "FAIL: drl-hil after SIGTERM exited $rc, expected 1"; exit 1; }
left "$T/term"
echo "HIL smoke test ok"
