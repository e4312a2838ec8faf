#!/usr/bin/env bash
# Firmware figures for compact-support policies (drl-train --features compact, support 1
# spacing): ball-pushing DRL and CRL policies trained here (BENCH_RUNS runs x BENCH_EPISODES
# episodes on seed 1, the paper's 25 x 1000 by default: the README's policies; the best of
# them by drl-eval, as reproduce_ballpush.sh chooses it), then on the states they decided on
# in drl-eval's logged greedy episodes: the greedy agreement of the fixed-point policy with the float one
# (drl-export --states), the exact cycles per decision by the profiler (drl-avr-profile,
# drl-avrprof, 200 decisions, mean) and mean / max over BENCH_STATES decisions of the simavr
# image (drl-flash --bench-states against drl-avrsim). Targets: worst <= 20 000 cycles, mean
# <= 12 000.
# The cycle means grow with the active features a state, so weak policies (fewer runs) flatter
# them.
# Env: DRL_BUILD (the build tree), BENCH_RUNS (25), BENCH_EPISODES (1000), BENCH_STATES (2000),
# BENCH_KEEP (a directory: the policies, their .qtab files and states are copied there).
set -euo pipefail
B=${DRL_BUILD:?DRL_BUILD must name the build tree}
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
PY=${DRL_PYTHON:-$ROOT/.venv/bin/python}
RUNS=${BENCH_RUNS:-25}
EPISODES=${BENCH_EPISODES:-1000}
N=${BENCH_STATES:-2000}
ELF=$B/firmware/atmega128-sim/drl-fw.elf
for f in "$B/bin/drl-avrsim" "$B/bin/drl-flash" "$B/bin/drl-train" "$B/bin/drl-eval" \
    "$B/bin/drl-export" "$B/bin/drl-avrprof" "$ELF"; do
    [[ -e $f ]] || { echo "compact firmware bench: missing $f (build, then make firmware)"; exit 1; }
done
W=$(mktemp -d)
SIM=
cleanup() {
    [[ -n $SIM ]] && kill "$SIM" 2>/dev/null
    wait 2>/dev/null
    rm -rf "$W"
}
trap cleanup EXIT

"$B/bin/drl-avrsim" --quiet "$ELF" > "$W/sim.log" 2>&1 &
SIM=$!
for _ in $(seq 100); do grep -q '^pty ' "$W/sim.log" 2>/dev/null && break; sleep 0.05; done
PTY=$(awk '/^pty /{print $2; exit}' "$W/sim.log")
[[ -n $PTY ]] || { echo "compact firmware bench: drl-avrsim did not start"; cat "$W/sim.log"; exit 1; }

echo "== firmware: compact ball-pushing policies ($RUNS runs x $EPISODES episodes, best of them) =="
for scheme in drl crl; do
    "$B/bin/drl-train" --problem ballpush --scheme "$scheme" --features compact --runs "$RUNS" \
        --episodes "$EPISODES" --quiet --out "$W/$scheme" > /dev/null 2> "$W/err" ||
        { cat "$W/err" >&2; exit 1; }
    "$B/bin/drl-eval" --problem ballpush --experiment "$W/$scheme" --quiet \
        --log "$W/eval-$scheme.lcmlog" > "$W/eval-$scheme.txt" 2> "$W/err" || { cat "$W/err" >&2; exit 1; }
    qt=$(sed -n 's/.*best policy:.* policy \([^ ]*\.qtab\).*/\1/p' "$W/eval-$scheme.txt" | head -1)
    sed -n 's/.*best policy: /  best policy: /p' "$W/eval-$scheme.txt"
    "$PY" -m decrl.tools.states "$W/eval-$scheme.lcmlog" -o "$W/states-$scheme.txt" > /dev/null
    "$B/bin/drl-export" --states "$W/states-$scheme.txt" "$qt" "$W/$scheme.pol" |
        sed -n 's/^robot slot: /  robot slot: /p; s/^states: /  agreement vs float policy on the logged states: /p'
    DRL_BUILD=$B "$PY" -m decrl.tools.avr_profile "$W/$scheme.pol" "$W/states-$scheme.txt" \
        -n 200 --lines 1 | sed -n 's/^cycles per decision: /  profiler (exact, 200 logged states): /p'
    out=$("$B/bin/drl-flash" --quiet --replace-problem --port "$PTY" --bench "$N" \
        --bench-states "$W/states-$scheme.txt" "$W/$scheme.pol" 2> /dev/null | grep '^bench:')
    printf '  simavr %s: %s\n' "$scheme" "${out#bench: }"
    if [[ -n ${BENCH_KEEP:-} ]]; then
        mkdir -p "$BENCH_KEEP"
        cp "$W/$scheme.pol" "$W/states-$scheme.txt" "$BENCH_KEEP/"
        cp "$qt" "$BENCH_KEEP/$scheme.qtab"
    fi
done
