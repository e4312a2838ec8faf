#!/usr/bin/env bash
# A reply left on the line by an earlier session must not break the next one: drl-flash
# --timeout 0 --info sends INFO and leaves at once (its replies arrive after it is gone), then
# drl-flash --mode greedy must get its own reply, 10 times of 10, against the real AVR image.
#   stale_reply.sh BIN_DIR FIRMWARE.elf WORK_DIR [ROUNDS]
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/../lib/procs.sh"
BIN=$1 ELF=$2 W=$3 N=${4:-10}
mkdir -p "$W"
"$BIN/drl-avrsim" --quiet "$ELF" > "$W/sim.log" 2>&1 &
procs_add $!
PTY=
for _ in $(seq 200); do PTY=$(awk '/^pty /{print $2; exit}' "$W/sim.log"); [[ -n $PTY ]] && break; sleep 0.02; done
[[ -n $PTY ]] || { echo "drl-avrsim did not start"; exit 1; }
ok=0
for i in $(seq "$N"); do
    "$BIN/drl-flash" --port "$PTY" --timeout 0 --info > /dev/null 2>&1 || true
    if "$BIN/drl-flash" --port "$PTY" --mode greedy > "$W/mode.out" 2>&1 &&
       grep -q 'mode greedy' "$W/mode.out"; then
        ok=$((ok + 1))
    else
        echo "round $i:"; cat "$W/mode.out"
    fi
    "$BIN/drl-flash" --port "$PTY" --mode direct > /dev/null 2>&1 || true
done
echo "stale reply then a new session: $ok of $N"
[[ $ok == "$N" ]]
