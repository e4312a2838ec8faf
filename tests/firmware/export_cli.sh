#!/usr/bin/env bash
# drl-export end to end: a synthetic .qtab -> .pol with the grid, random and --states reports;
# --c-source from a .qtab and from a .pol; a corrupt .pol is refused; a compact policy exports
# (version 3) and decides in the image as on the host, a tile-coded one is refused. The baked C file is
# linked into the simavr image (firmware/CMakeLists.txt, target drl-fw-sim-baked) and drl-avrsim
# must boot that policy from slot 0 (the `make flash-isp` path, short of avrdude).
#   export_cli.sh BIN_DIR SOURCE_DIR WORK_DIR
set -euo pipefail
. "$(dirname "${BASH_SOURCE[0]}")/../lib/procs.sh"
BIN=$1 SRC=$2 W=$3
mkdir -p "$W"
"$BIN/drl-polgen" drl-ballpush 3 "$W/p.qtab"
printf '# rho gamma phi v_w\n0.5 0.1 -0.2 0.01\n0.2,0.0,0.3,-0.1\n\n0.9 -0.5 0.5 0.15\n' > "$W/states.txt"
out=$("$BIN/drl-export" --grid 5 --random 1000 --states "$W/states.txt" --c-source "$W/p.c" \
      "$W/p.qtab" "$W/p.pol")
echo "$out"
grep -q '^grid: 625 states' <<<"$out"
grep -q '^random: 1000 states' <<<"$out"
grep -q '^states: 3 states' <<<"$out"
grep -q 'section(".polslot0")' "$W/p.c"
"$BIN/drl-export" --c-source "$W/p2.c" "$W/p.pol"
cmp "$W/p.c" "$W/p2.c"
cp "$W/p.pol" "$W/bad.pol"
printf '\x55' | dd of="$W/bad.pol" bs=1 seek=700 conv=notrunc status=none
if "$BIN/drl-export" --c-source "$W/bad.c" "$W/bad.pol" 2>/dev/null; then
    echo "a corrupt .pol was accepted"; exit 1
fi
# A compact policy (drl-train --features compact) exports as format version 3 and boots below
# like a dense one would; tile coding is refused by name.
"$BIN/drl-train" --problem ballpush --scheme drl --features compact --runs 1 --episodes 5 \
    --quiet --overwrite --out "$W/compact" > /dev/null 2>&1
out=$("$BIN/drl-export" --random 1000 "$W/compact/policies/drl-run00.qtab" "$W/c.pol")
echo "$out"
grep -q '^policy ballpush/drl: 4 dims, 625 features (compact, support 1 spacings, format version 3)' <<<"$out"
[[ $(od -An -tu2 -j4 -N2 "$W/c.pol" | tr -d ' ') == 3 ]]
"$BIN/drl-train" --problem ballpush --scheme drl --features tiles --runs 1 --episodes 2 \
    --quiet --overwrite --out "$W/tiles" > /dev/null 2>&1
if "$BIN/drl-export" "$W/tiles/policies/drl-run00.qtab" "$W/t.pol" 2> "$W/t.err"; then
    echo "a tile-coded policy was exported"; exit 1
fi
grep -q 'features tiles; the firmware evaluates gauss and compact policies only' "$W/t.err"
# The baked image: firmware/ configured with the avr-gcc toolchain and this policy.
cmake -S "$SRC/firmware" -B "$W/avr" -G Ninja -DCMAKE_TOOLCHAIN_FILE="$SRC/cmake/avr-gcc.cmake" \
    -DDRL_FW_OUT="$W/avr/out" -DDRL_FW_BAKED_POLICY="$W/p.c" > "$W/avr-configure.log"
cmake --build "$W/avr" --target drl-fw-sim-baked > "$W/avr-build.log"
ELF="$W/avr/out/atmega128-sim-baked/drl-fw.elf"
"$BIN/drl-avrsim" --quiet "$ELF" > "$W/sim.log" 2>&1 &
procs_add $!
for _ in $(seq 600); do grep -q '^pty ' "$W/sim.log" && break; sleep 0.05; done
PTY=$(awk '/^pty /{print $2; exit}' "$W/sim.log")
info=$("$BIN/drl-flash" --port "$PTY" --info)
echo "$info"
grep -q 'policy: slot 0 seq 1, ballpush/drl' <<<"$info"
# The compact policy uploaded to that image: its decisions are the host evaluator's.
out=$("$BIN/drl-flash" --quiet --replace-problem --port "$PTY" --bench 50 "$W/c.pol" 2>/dev/null)
echo "$out"
grep -q '^bench: .*equal to host evaluator 50 / 50' <<<"$out"
echo "export_cli OK"
