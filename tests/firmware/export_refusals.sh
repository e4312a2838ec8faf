#!/usr/bin/env bash
# drl-export and drl-eval refuse what they cannot use, naming it, and write nothing: NaN and
# huge weights (the first bad one named), unknown problem names, a .pol given to quantise (or
# with options that only apply to a .qtab), an output that is an input, --states lines that are
# not states (with their line number); drl-eval --experiment of an unfinished experiment with a
# missing policy ends without a leak (the sanitizer tree's LeakSanitizer is the judge).
#   export_refusals.sh BIN_DIR TEST_BIN_DIR WORK_DIR
set -euo pipefail
BIN=$1 TBIN=$2 W=$3
rm -rf "$W"
mkdir -p "$W"
cd "$W"
fail() { echo "FAIL: $*"; exit 1; }
# expect CODE MESSAGE CMD...: exit CODE, MESSAGE on stderr, and no o.pol/o.c written.
expect() {
  local code=$1 msg=$2; shift 2
  rm -f o.pol o.c
  rc=0; "$@" > out.txt 2> err.txt || rc=$?
  [ $rc -eq "$code" ] || fail "$*: exit $rc, expected $code; stderr: $(cat err.txt)"
  grep -qF -- "$msg" err.txt || fail "$*: stderr lacks '$msg': $(cat err.txt)"
  [ ! -e o.pol ] && [ ! -e o.c ] || fail "$*: wrote an output"
}
"$BIN/drl-polgen" drl-ballpush 3 p.qtab > /dev/null
"$BIN/drl-export" --grid 3 p.qtab p.pol > /dev/null
cp p.qtab keep.qtab

# Weights: the first bad one is named (agent, action, feature).
"$TBIN/qtab_patch" p.qtab nan.qtab weight 0 7 nan
"$TBIN/qtab_patch" nan.qtab nan2.qtab weight 1 3 nan
"$TBIN/qtab_patch" p.qtab huge.qtab weight 1 0 3e38
"$TBIN/qtab_patch" p.qtab inf.qtab weight 0 0 -inf
expect 1 "nan.qtab: agent 0 action 0 feature 7: weight nan; wants a finite number" \
    "$BIN/drl-export" nan.qtab o.pol
expect 1 "nan2.qtab: agent 0 action 0 feature 7: weight nan" "$BIN/drl-export" nan2.qtab o.pol
expect 1 "huge.qtab: agent 1 action 0 feature 0: weight 3e+38" "$BIN/drl-export" huge.qtab o.pol
expect 1 "inf.qtab: agent 0 action 0 feature 0: weight -inf" \
    "$BIN/drl-export" --c-source o.c inf.qtab

# Problem names: only the problems that exist.
"$TBIN/qtab_patch" p.qtab none.qtab problem nonesuch
"$TBIN/qtab_patch" p.qtab aaa.qtab problem AAAAAAAAAAAAAAAA
expect 1 "none.qtab: unknown problem 'nonesuch' (have: mcar3d ballpush dribbling tiny)" \
    "$BIN/drl-export" none.qtab o.pol
expect 1 "unknown problem 'AAAAAAAAAAAAAAA'" "$BIN/drl-export" aaa.qtab o.pol

# A .pol to quantise: refused; baking it (--c-source alone) still works.
expect 2 "p.pol is already a fixed-point policy (.pol)" "$BIN/drl-export" p.pol o.pol
expect 2 "--grid does not apply to a fixed-point policy (.pol) input" \
    "$BIN/drl-export" --grid 3 --c-source o.c p.pol
expect 2 "--states does not apply" "$BIN/drl-export" --states p.qtab --c-source o.c p.pol
"$BIN/drl-export" --c-source baked.c p.pol
grep -q 'section(".polslot0")' baked.c || fail "baking a .pol"
: > empty.pol
expect 1 "empty.pol is empty (0 bytes): not a policy" "$BIN/drl-export" empty.pol o.pol

# An output that is an input: the input stays as it was.
expect 2 "the output policy p.qtab is the input policy: refused" "$BIN/drl-export" p.qtab p.qtab
expect 2 "the output policy ./p.qtab is the input policy" "$BIN/drl-export" p.qtab ./p.qtab
ln -s p.qtab link.qtab
expect 2 "the output policy link.qtab is the input policy" "$BIN/drl-export" p.qtab link.qtab
expect 2 "--c-source p.qtab is the input policy" "$BIN/drl-export" --c-source p.qtab p.qtab o.pol
printf '0 0 0 0\n' > st.txt
expect 2 "the output policy st.txt is --states" "$BIN/drl-export" --states st.txt p.qtab st.txt
cmp -s p.qtab keep.qtab || fail "the input policy was changed"
grep -qx '0 0 0 0' st.txt || fail "the states file was changed"

# --states: strict, with the line number.
printf '# rho gamma phi v_w\n0.5 0.1 -0.2 0.01\n0.2 nan 0.3 -0.1\n' > s1.txt
printf 'rho gamma phi v_w\n0 0 0 0\n\n0 0 0 0 0\n' > s2.txt
printf '0 0 0 1e400\n' > s3.txt
printf '0 0 0 0x\n' > s4.txt
expect 2 "--states s1.txt: line 3: nan is not a finite number" \
    "$BIN/drl-export" --states s1.txt p.qtab o.pol
expect 2 "--states s2.txt: line 4: 5 numbers; the policy's states have 4" \
    "$BIN/drl-export" --states s2.txt p.qtab o.pol
expect 2 "--states s3.txt: line 1: 1e400 is not a finite number" \
    "$BIN/drl-export" --states s3.txt p.qtab o.pol
expect 2 "--states s4.txt: line 1: '0x' is not a number" \
    "$BIN/drl-export" --states s4.txt p.qtab o.pol
printf 'rho gamma phi v_w\n0.5 0.1 -0.2 0.01\n0.2,0.0,0.3,-0.1\n' > good.txt
"$BIN/drl-export" --grid 3 --states good.txt p.qtab o.pol > out.txt
grep -q '^states: 2 states' out.txt || fail "good states: $(cat out.txt)"

# drl-eval: the same weight check, naming the first bad weight.
expect 1 "nan.qtab: agent 0 action 0 feature 7: weight nan" \
    "$BIN/drl-eval" --problem ballpush --episodes 2 nan.qtab
expect 1 "huge.qtab: agent 1 action 0 feature 0: weight 3e+38" \
    "$BIN/drl-eval" --problem ballpush --episodes 2 huge.qtab
# drl-polgen: a negative seed is a seed out of range, not an unknown option "-1".
expect 2 "SEED -1: out of range; wants an integer in 0.." "$BIN/drl-polgen" tiny -1 o.pol

# drl-eval: an output that is a policy given is refused; the policy stays.
cp p.qtab keep2.qtab
rc=0; "$BIN/drl-eval" --problem ballpush --episodes 2 --log p.qtab p.qtab > /dev/null 2> err.txt || rc=$?
[ $rc -eq 2 ] && grep -qF -- "--log p.qtab is the policy file p.qtab: refused" err.txt ||
  fail "drl-eval --log over its policy: exit $rc: $(cat err.txt)"
rc=0; "$BIN/drl-eval" --problem ballpush --episodes 2 --summary ./p.qtab p.qtab > /dev/null 2> err.txt || rc=$?
[ $rc -eq 2 ] && grep -qF -- "--summary ./p.qtab is the policy file p.qtab" err.txt ||
  fail "drl-eval --summary over its policy: exit $rc: $(cat err.txt)"
rc=0; "$BIN/drl-eval" --problem ballpush --episodes 2 --log s.txt --summary s.txt p.qtab > /dev/null 2> err.txt || rc=$?
[ $rc -eq 2 ] && grep -qF -- "--log and --summary are the same file s.txt" err.txt ||
  fail "drl-eval --log = --summary: exit $rc: $(cat err.txt)"
cmp -s p.qtab keep2.qtab || fail "drl-eval changed the policy"

# drl-eval --experiment of an unfinished experiment whose listed policy is missing: refused
# with the file named (and, in the sanitizer tree, without a leak report).
"$BIN/drl-train" --problem mcar3d --scheme drl --runs 2 --episodes 2 --quiet --out exp > /dev/null 2>&1
sed -i 's/"status":[[:space:]]*"complete"/"status": "running"/' exp/manifest.json
rm exp/policies/drl-run01.qtab
expect 1 "drl-run01.qtab" "$BIN/drl-eval" --problem mcar3d --episodes 2 --experiment exp
grep -q "the experiment did not finish" err.txt || fail "unfinished experiment: $(cat err.txt)"

# drl-eval --experiment with a run whose weights diverged: that run is left out of the choice
# (named), the other evaluated, the summary counts both; all diverged: refused. A policy file
# given by name with such weights stays refused (above).
"$BIN/drl-train" --problem ballpush --scheme drl --runs 2 --episodes 2 --quiet --out exp2 > /dev/null 2>&1
"$TBIN/qtab_patch" exp2/policies/drl-run00.qtab bad.qtab weight 0 0 -inf
mv bad.qtab exp2/policies/drl-run00.qtab
rc=0; "$BIN/drl-eval" --problem ballpush --episodes 3 --select-episodes 2 --quiet \
    --experiment exp2 --summary exp2/best.txt > out.txt 2> err.txt || rc=$?
[ $rc -eq 0 ] || fail "experiment with a diverged run: exit $rc: $(cat err.txt)"
grep -qF "drl-run00.qtab: agent 0 action 0 feature 0: weight -inf; wants a finite number within +-1e+06: a diverged run, left out of the choice" err.txt ||
  fail "diverged run not named: $(cat err.txt)"
grep -q "drl-run01.qtab" exp2/best.txt || fail "the other run not chosen: $(cat exp2/best.txt)"
grep -q '"candidates":[[:space:]]*2' exp2/best.json && grep -q '"left_out_diverged":[[:space:]]*1' exp2/best.json ||
  fail "summary does not count the diverged run: $(cat exp2/best.json)"
"$TBIN/qtab_patch" exp2/policies/drl-run01.qtab bad.qtab weight 1 2 nan
mv bad.qtab exp2/policies/drl-run01.qtab
cp exp2/best.json keep-best.json
expect 1 "every one of its 2 run(s) diverged" "$BIN/drl-eval" --problem ballpush --episodes 3 \
    --quiet --experiment exp2 --summary exp2/best.txt
cmp -s exp2/best.json keep-best.json || fail "a refused evaluation replaced the summary"
echo "export_refusals OK"
