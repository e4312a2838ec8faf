#!/usr/bin/env bash
# Firmware figures: cycles per greedy decision of the real AVR image in simavr (drl-avrsim) for
# synthetic policies of the ball-pushing shapes (4 dims x 5 cores = 625 features; DRL agents of
# 7 and 3 actions, CRL 15 joint actions) and the best trained ones, with every feature down to
# the format's resolution (gmin 0) and with features below 16/65536 skipped, and flash/RAM from
# the size report. Target: <= 20 000 cycles at 14.7456 MHz.
# Env: DRL_BUILD (the CMake build tree; its firmware/ holds the AVR images). BENCH_STATES (200).
set -euo pipefail
B=${DRL_BUILD:?DRL_BUILD must name the build tree}
N=${BENCH_STATES:-200}
ELF=$B/firmware/atmega128-sim/drl-fw.elf
SIZE=$B/firmware/atmega64/size.txt
for f in "$B/bin/drl-avrsim" "$B/bin/drl-flash" "$B/bin/drl-polgen" "$B/bin/drl-export" "$ELF"; do
    [[ -e $f ]] || { echo "firmware bench: missing $f (build, then make firmware)"; exit 1; }
done
W=$(mktemp -d)
SIM=
cleanup() { [[ -n $SIM ]] && kill "$SIM" 2>/dev/null; wait 2>/dev/null; rm -rf "$W"; }
trap cleanup EXIT

"$B/bin/drl-avrsim" --quiet "$ELF" > "$W/sim.log" 2>&1 &
SIM=$!
for _ in $(seq 100); do grep -q '^pty ' "$W/sim.log" 2>/dev/null && break; sleep 0.05; done
PTY=$(awk '/^pty /{print $2; exit}' "$W/sim.log")
[[ -n $PTY ]] || { echo "firmware bench: drl-avrsim did not start"; cat "$W/sim.log"; exit 1; }

echo "== firmware: cycles per decision in simavr (ATmega128 core, same code as the ATmega64) =="
for shape in drl-ballpush crl-ballpush; do
    "$B/bin/drl-polgen" "$shape" 7 "$W/$shape.qtab"
    for gmin in 0 0.000244140625; do
        "$B/bin/drl-export" --gmin "$gmin" --random 20000 "$W/$shape.qtab" "$W/$shape.pol" \
            | sed -n 's/^random: /  agreement vs float policy: /p' > "$W/agree.txt"
        out=$("$B/bin/drl-flash" --quiet --replace-problem --port "$PTY" --bench "$N" "$W/$shape.pol" | grep '^bench:')
        printf '%s gmin %s/65536: %s\n' "$shape" "$(awk -v g="$gmin" 'BEGIN{printf "%d", g*65536}')" "${out#bench: }"
        cat "$W/agree.txt"
    done
done
# The best trained ball-pushing policies, when `make reproduce-ballpush` has produced them:
# the same random states as above, then the states they decided on in drl-eval's logged
# greedy episodes (drl-states; the distribution the robot meets), with the greedy
# agreement of the fixed-point policy against the float one on all of those states.
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
DRL_PYTHON=${DRL_PYTHON:-$ROOT/.venv/bin/python}
for scheme in drl crl; do
    ev=$ROOT/results/ballpush/eval-$scheme.txt
    [[ -f $ev ]] || continue
    qt=$(sed -n 's/.*best policy:.* policy \([^ ]*\.qtab\).*/\1/p' "$ev" | head -1)
    [[ -n $qt && $qt != /* ]] && qt=$ROOT/$qt # drl-eval names it relative to the tree or absolute
    [[ -n $qt && -f $qt ]] || continue
    for gmin in 0 0.000244140625; do
        g=$(awk -v g="$gmin" 'BEGIN{printf "%d", g*65536}')
        st=
        if [[ -f $ROOT/results/ballpush/eval-$scheme.lcmlog ]] &&
            "$DRL_PYTHON" -m decrl.tools.states "$ROOT/results/ballpush/eval-$scheme.lcmlog" \
                -o "$W/states-$scheme.txt" > /dev/null; then
            st=$W/states-$scheme.txt
        fi
        "$B/bin/drl-export" --gmin "$gmin" ${st:+--states "$st"} "$qt" "$W/best-$scheme.pol" \
            | sed -n 's/^states: /  agreement vs float policy on the logged states: /p'
        out=$("$B/bin/drl-flash" --quiet --replace-problem --port "$PTY" --bench "$N" "$W/best-$scheme.pol" | grep '^bench:')
        printf 'best real %s (%s) gmin %s/65536: %s\n' "$scheme" "$qt" "$g" "${out#bench: }"
        if [[ -n $st ]]; then
            out=$("$B/bin/drl-flash" --quiet --replace-problem --port "$PTY" --bench "$N" --bench-states "$st" \
                "$W/best-$scheme.pol" | grep '^bench:')
            printf 'best real %s (%s) gmin %s/65536: %s\n' "$scheme" "$qt" "$g" "${out#bench: }"
        fi
    done
done
echo "== firmware: ATmega64 image size ($SIZE) =="
cat "$SIZE"
