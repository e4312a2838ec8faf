#!/usr/bin/env bash
# drl-track --calibrate --click as a user does it: the window on a virtual X display (xvfb-run),
# the four corners clicked with xdotool at the frame pixels where the field's corners are. The
# pixels come from the automatic calibration of the same frame (another code path): clicking
# there must give the same calibration; Backspace must take a wrong click back; Esc must
# cancel with an error and write nothing; corners clicked a quarter turn out of order must still
# give the same calibration (the calibration finds the goal end from the goal box and orders the
# corners itself, so a user's order slip cannot turn the field); and --click-colours: the two
# patches and the ball clicked where the colour search found them give the search's windows.
# Usage: click_xvfb.sh BIN_DIR
set -euo pipefail
BIN=$1
# In the sanitizer build: the GUI libraries' own end-of-process allocations are not ours, and
# libxkbcommon's strndup of a counted string trips strict_string_checks (a false positive).
export LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}suppressions=$(cd "$(dirname "$0")" && pwd)/lsan_gui.supp"
export ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}strict_string_checks=0"
export PROCS_LIB="$(cd "$(dirname "$0")/../lib" && pwd)/procs.sh"
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$BIN/drl-camera" --script empty --frames 1 --png "$T/empty.png" > /dev/null
"$BIN/drl-track" --calibrate "$T/auto.yml" --image "$T/empty.png" > "$T/auto.out" 2>&1 ||
    { cat "$T/auto.out"; fail "automatic calibration"; }
# "corners (u0, v0) (u1, v1) (u2, v2) (u3, v3) px; camera at (x, y, z) m"
corners=$(grep -o 'corners ([^;]*px' "$T/auto.out" | tr -d '(),' | awk '{for (i = 2; i <= 9; i++) printf "%d ", $i + 0.5}')
camera() { grep -o 'camera at ([^)]*)' "$1" | tr -d '(),' | awk '{print $3, $4, $5}'; }
read -r -a c <<< "$corners"
[[ ${#c[@]} == 8 ]] || fail "corners not found in: $(cat "$T/auto.out")"

# click_run NAME KEYS_AND_POINTS...: runs drl-track --click on the virtual display and feeds it
# the given actions: "x,y" is a click at frame pixel (x, y), "key:NAME" a key press.
cat > "$T/click.sh" <<'SH'
set -euo pipefail
. "$PROCS_LIB"
out=$1 yml=$2 img=$3 bin=$4 mode=$5
shift 5
"$bin/drl-track" --calibrate "$yml" --image "$img" "$mode" > "$out" 2>&1 &
p=$!
procs_add "$p"
w=$(timeout 20 xdotool search --sync --onlyvisible --name "drl-track $mode" | head -1)
sleep 0.5
for a in "$@"; do
    case $a in
        key:*) xdotool key --window "$w" "${a#key:}" ;;
        *) xdotool mousemove --window "$w" "${a%,*}" "${a#*,}" click 1 ;;
    esac
    sleep 0.3
done
st=0
wait "$p" || st=$?
procs_forget "$p"
echo "exit $st" >> "$out"
SH
click_run() {
    local name=$1
    shift
    timeout 60 xvfb-run -a -s "-screen 0 1024x768x24" bash "$T/click.sh" "$T/$name.out" \
        "$T/$name.yml" "${IMG:-$T/empty.png}" "$BIN" "${MODE:---click}" "$@" ||
        { cat "$T/$name.out" 2> /dev/null; fail "$name: xvfb-run, xdotool or drl-track failed"; }
}
p0=${c[0]},${c[1]} p1=${c[2]},${c[3]} p2=${c[4]},${c[5]} p3=${c[6]},${c[7]}

# 1. The corners in order, after a wrong first click taken back with Backspace.
click_run ok 320,240 key:BackSpace "$p0" "$p1" "$p2" "$p3"
grep -q '^exit 0' "$T/ok.out" || { cat "$T/ok.out"; fail "click calibration failed"; }
[[ -s $T/ok.yml ]] || fail "no config written"
# The same field in the image: refined corners within 0.5 px, the camera above the same point
# within 5 mm. (Its height is less well determined by one near-vertical view: the
# self-calibration trades focal length against height, and the two runs, started from other
# corner estimates, may differ there by a centimetre or two.)
refined() { grep -o 'corners ([^;]*px' "$1" | tr -d '(),' | awk '{for (i = 2; i <= 9; i++) printf "%s ", $i}'; }
awk -v a="$(refined "$T/auto.out")" -v b="$(refined "$T/ok.out")" 'BEGIN { n = split(a, p)
    split(b, q); if (n != 8) exit 1; for (i = 1; i <= 8; i++) if ((p[i] - q[i])^2 > 0.25) exit 1 }' ||
    fail "clicked corners ($(refined "$T/ok.out")) are not the automatic ones ($(refined "$T/auto.out"))"
read -r ax ay az <<< "$(camera "$T/auto.out")"
read -r kx ky kz <<< "$(camera "$T/ok.out")"
awk -v a="$ax $ay" -v b="$kx $ky" 'BEGIN { split(a, p); split(b, q)
    exit !(sqrt((p[1] - q[1])^2 + (p[2] - q[2])^2) < 0.005) }' ||
    fail "clicked camera ($kx $ky $kz) is not above the automatic one ($ax $ay $az)"
echo "ok: clicked corners give the automatic calibration (camera $kx $ky $kz m, automatic $ax $ay $az m)"

# 2. Esc cancels: an error that says so, no config.
click_run esc "$p0" key:Escape
grep -q 'cancelled' "$T/esc.out" && ! grep -q '^exit 0' "$T/esc.out" ||
    { cat "$T/esc.out"; fail "Esc did not cancel"; }
[[ ! -e $T/esc.yml ]] || fail "a cancelled calibration wrote a config"
echo "ok: Esc cancels and writes nothing"

# 3. The corners a quarter turn out of order: the same field (the goal box fixes the order).
click_run turned "$p1" "$p2" "$p3" "$p0"
grep -q '^exit 0' "$T/turned.out" || { cat "$T/turned.out"; fail "out-of-order clicks failed"; }
awk -v a="$(refined "$T/auto.out")" -v b="$(refined "$T/turned.out")" 'BEGIN { n = split(a, p)
    split(b, q); if (n != 8) exit 1; for (i = 1; i <= 8; i++) if ((p[i] - q[i])^2 > 0.25) exit 1 }' ||
    fail "out-of-order clicks gave corners $(refined "$T/turned.out"), not $(refined "$T/auto.out")"
echo "ok: corners clicked out of order are put in field order (by the goal box)"

# 4. --click-colours on a still with the robot and the ball: clicked where the search found
# them, the same windows as the search's.
"$BIN/drl-camera" --script still --frames 1 --png "$T/still.png" --front-bgr 30,200,230 \
    --back-bgr 210,140,0 > /dev/null
"$BIN/drl-track" --calibrate "$T/search.yml" --image "$T/still.png" --sample-colours > "$T/search.out" 2>&1 ||
    { cat "$T/search.out"; fail "colour search"; }
at() { grep -o "$1 at ([0-9.]*, [0-9.]*) px" "$T/search.out" | tr -d '(),' | awk '{printf "%d,%d", $(NF-2) + 0.5, $(NF-1) + 0.5}'; }
IMG=$T/still.png MODE=--click-colours click_run colours "$(at "front patch")" "$(at "back patch")" "$(at ball)"
grep -q '^exit 0' "$T/colours.out" || { cat "$T/colours.out"; fail "--click-colours failed"; }
for w in hsv_front hsv_back hsv_ball; do
    [[ $(grep "^$w:" "$T/colours.yml") == "$(grep "^$w:" "$T/search.yml")" ]] ||
        fail "clicked $w $(grep "^$w:" "$T/colours.yml") is not the search's $(grep "^$w:" "$T/search.yml")"
done
echo "ok: patches and ball clicked give the search's colour windows"
echo "click OK"
