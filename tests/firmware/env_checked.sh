#!/usr/bin/env bash
# Environment variables are checked like options: DRL_AVRSIM_LOG (simavr's log level, 0..4)
# that is not an integer in range ends drl-avrsim with exit 2 naming it (atoi took "abc" as 0).
#   env_checked.sh BIN_DIR ELF
set -uo pipefail
BIN=$1 ELF=$2
fail=0
for v in abc -1 5 1.5 ""; do
  err=$(DRL_AVRSIM_LOG="$v" timeout 10 "$BIN/drl-avrsim" --max-seconds 0.01 "$ELF" 2>&1 > /dev/null); rc=$?
  if [ $rc -ne 2 ] || ! grep -qF "DRL_AVRSIM_LOG $v:" <<<"$err"; then
    echo "FAIL: DRL_AVRSIM_LOG='$v': exit $rc: $err"; fail=1
  fi
done
err=$(DRL_AVRSIM_LOG=0 timeout 20 "$BIN/drl-avrsim" --quiet --max-seconds 0.01 "$ELF" 2>&1 > /dev/null); rc=$?
[ $rc -eq 0 ] || { echo "FAIL: DRL_AVRSIM_LOG=0: exit $rc: $err"; fail=1; }
[ $fail -eq 0 ] && echo "env_checked OK"
exit $fail
