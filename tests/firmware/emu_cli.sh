#!/usr/bin/env bash
# drl-robot-emu: prints its pty, takes an upload from drl-flash into its flash file, keeps the
# policy across a restart, answers bracket commands; a cut upload leaves the old policy.
#   emu_cli.sh BIN_DIR WORK_DIR
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/../lib/procs.sh"
BIN=$1 W=$2
mkdir -p "$W"
rm -f "$W/flash.bin"
"$BIN/drl-polgen" drl-ballpush 4 "$W/a.qtab"
"$BIN/drl-polgen" crl-ballpush 5 "$W/b.qtab"
"$BIN/drl-export" "$W/a.qtab" "$W/a.pol" > /dev/null
"$BIN/drl-export" "$W/b.qtab" "$W/b.pol" > /dev/null
EMU=
# start: up to 30 s for the pty line (seconds under valgrind or a sanitizer, on a busy machine)
start() {
    "$BIN/drl-robot-emu" --quiet --flash "$W/flash.bin" > "$W/emu.log" 2>&1 &
    EMU=$!
    procs_add "$EMU"
    for _ in $(seq 600); do grep -q '^pty ' "$W/emu.log" && break; sleep 0.05; done
    PTY=$(awk '/^pty /{print $2; exit}' "$W/emu.log")
}
stop() { procs_stop "$EMU"; EMU=; }
start
grep -q '^policy none' "$W/emu.log"
"$BIN/drl-flash" --quiet --port "$PTY" "$W/a.pol" | grep -q '^uploaded and verified'
"$BIN/drl-flash" --quiet --port "$PTY" --replace-problem --stop-after 4000 "$W/b.pol" > /dev/null
# cut inside the last chunk, at the file's end, past it: never committed
size=$(stat -c %s "$W/b.pol")
for cut in $((size - 1)) "$size" $((size + 100)); do
    out=$("$BIN/drl-flash" --quiet --port "$PTY" --replace-problem --stop-after "$cut" "$W/b.pol")
    grep -q '^upload stopped after' <<<"$out"
    "$BIN/drl-flash" --port "$PTY" --info | grep -q 'ballpush/drl' || {
        echo "emu_cli: --stop-after $cut of $size bytes committed the policy" >&2; exit 1; }
done
stop
start
grep -q '^policy live' "$W/emu.log"
info=$("$BIN/drl-flash" --port "$PTY" --info)
echo "$info"
grep -q 'ballpush/drl' <<<"$info"
# a stock MiaBot command: [?] answers with the version
exec 3<>"$PTY"
printf '[?]' >&3
IFS= read -r -t 2 -d '>' reply <&3 || true
exec 3>&-
echo "version reply: $reply>"
[[ $reply == "<drl-fw 1.1 host" ]]
echo "emu_cli OK"
