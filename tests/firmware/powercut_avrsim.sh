#!/usr/bin/env bash
# Power cuts of the real AVR image: drl-avrsim with --flash-image is killed (SIGKILL: no chance
# to save anything) at random points of policy uploads (odd cuts anywhere in the upload, even
# cuts inside the commit: between the last byte sent and the verified reply, where the robot
# checks the new slot and writes its header), then started again on the same image.
# After every restart the robot must run the policy it had before the upload or the new one
# (never none: 0 lost; never bytes of neither: 0 corrupt), and the new one if drl-flash had
# already reported it verified.
#   powercut_avrsim.sh BIN_DIR FIRMWARE.elf WORK_DIR [CUTS] [SEED]
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/../lib/procs.sh"
BIN=$1 ELF=$2 W=$3 CUTS=${4:-8} SEED=${5:-1}
mkdir -p "$W"
rm -f "$W/nv.img"
RANDOM=$SEED
"$BIN/drl-polgen" drl-ballpush 4 "$W/a.qtab"
"$BIN/drl-polgen" drl-ballpush 5 "$W/b.qtab"
"$BIN/drl-export" "$W/a.qtab" "$W/a.pol" > /dev/null
"$BIN/drl-export" "$W/b.qtab" "$W/b.pol" > /dev/null
crc() { od -An -tx4 -j $(( $(stat -c %s "$1") - 4 )) -N4 "$1" | tr -d ' '; }
CA=$(crc "$W/a.pol") CB=$(crc "$W/b.pol")
SIM= PTY=
start() {
    # Empty the log here, not only in the background job's redirection: that one may run after
    # the loop below has read the last run's pty name.
    : > "$W/sim.log"
    "$BIN/drl-avrsim" --quiet --flash-image "$W/nv.img" "$ELF" > "$W/sim.log" 2>&1 &
    SIM=$!
    procs_add "$SIM"
    PTY=
    for _ in $(seq 200); do
        PTY=$(awk '/^pty /{print $2; exit}' "$W/sim.log")
        [[ -n $PTY ]] && break
        sleep 0.02
    done
    [[ -n $PTY ]] || { echo "drl-avrsim did not start"; cat "$W/sim.log"; exit 1; }
}
cut() { kill -KILL "$SIM"; wait "$SIM" 2>/dev/null || true; procs_forget "$SIM"; SIM=; }
live_crc() {
    "$BIN/drl-flash" --port "$PTY" --timeout 3000 --info | awk '/^policy: none/{print "none"}
        /^policy: slot/{for (i = 1; i <= NF; i++) if ($i == "crc") {sub(",", "", $(i+1)); print $(i+1)}}'
}
now_ms() { echo $(( $(date +%s%N) / 1000000 )); }
# waits until drl-flash's progress (in FILE) shows every byte sent; prints when, or nothing
wait_all_sent() {
    local f=$1 n=$2
    for _ in $(seq 3000); do
        grep -q "$n / $n bytes" "$f" 2>/dev/null && { now_ms; return; }
        sleep 0.005
    done
}
start
LEN=$(stat -c %s "$W/a.pol")
t0=$(now_ms)
"$BIN/drl-flash" --port "$PTY" "$W/a.pol" > "$W/flash.out" 2>&1 &
FL=$!
procs_add "$FL"
t_sent=$(wait_all_sent "$W/flash.out" "$LEN")
wait "$FL"
procs_forget "$FL"
grep -q '^uploaded and verified' "$W/flash.out"
t1=$(now_ms)
up_ms=$((t1 - t0)) commit_ms=$((t1 - ${t_sent:-$t0}))
echo "a full upload took $up_ms ms, $commit_ms of them from the last byte sent to verified"
cut
start
[[ $(live_crc) == "$CA" ]] || { echo "FAIL: a verified upload did not survive a power cut"; exit 1; }
cur=$CA
lost=0 corrupt=0 new_live=0
for i in $(seq "$CUTS"); do
    if [[ $cur == "$CA" ]]; then next=b want=$CB; else next=a want=$CA; fi
    "$BIN/drl-flash" --port "$PTY" --timeout 500 "$W/$next.pol" > "$W/flash.out" 2>&1 &
    FL=$!
    procs_add "$FL"
    if (( i % 2 )); then
        # anywhere in the upload, or a little after it
        ms=$(( (RANDOM * 32768 + RANDOM) % (up_ms * 11 / 10) ))
        where="${ms} ms into the upload"
    else
        # in the commit: after the last byte went out, before (or just after) verified
        wait_all_sent "$W/flash.out" "$LEN" > /dev/null
        ms=$(( (RANDOM * 32768 + RANDOM) % (commit_ms * 12 / 10 + 1) ))
        where="${ms} ms after the last byte"
    fi
    sleep "$(printf '%d.%03d' $((ms / 1000)) $((ms % 1000)))"
    cut
    wait "$FL" 2>/dev/null || true
    procs_forget "$FL"
    verified=0
    grep -q '^uploaded and verified' "$W/flash.out" && verified=1
    start
    got=$(live_crc)
    if [[ $got == none || -z $got ]]; then
        lost=$((lost + 1)); state=LOST
    elif [[ $got != "$cur" && $got != "$want" ]]; then
        corrupt=$((corrupt + 1)); state=CORRUPT
    elif [[ $verified == 1 && $got != "$want" ]]; then
        lost=$((lost + 1)); state="LOST (verified upload gone)"
    else
        state=ok
    fi
    [[ $got == "$want" ]] && { new_live=$((new_live + 1)); cur=$want; }
    echo "cut $i ${where} of $next.pol: live crc $got (verified $verified) $state"
done
cut
echo "power cuts $CUTS: lost $lost, corrupt $corrupt, new policy live after $new_live"
[[ $lost == 0 && $corrupt == 0 ]]
# the image must have mattered: the policies were kept across restarts, so a run without it
# starts empty
: > "$W/sim.log"
"$BIN/drl-avrsim" --quiet "$ELF" > "$W/sim.log" 2>&1 &
SIM=$!
procs_add "$SIM"
for _ in $(seq 200); do PTY=$(awk '/^pty /{print $2; exit}' "$W/sim.log"); [[ -n $PTY ]] && break; sleep 0.02; done
[[ $(live_crc) == none ]]
cut
echo "powercut OK"
