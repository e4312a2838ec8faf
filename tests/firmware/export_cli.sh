#!/usr/bin/env bash
# drl-export end to end: a synthetic .qtab -> .pol with the grid, random and --states reports;
# --c-source from a .qtab and from a .pol; a corrupt .pol is refused. The baked C file is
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
echo "export_cli OK"
