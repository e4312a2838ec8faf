#!/usr/bin/env bash
# drl-link refuses an option its mode does not use (it used to ignore it): --policy and
# --wheels in onboard mode (the default), --reply-timeout in host mode; exit 2, the option
# named, before anything is opened (no LCM, no serial port; memq:// all the same, so a
# drl-link that went on would stay off the network; it waits for the port: the timeout).
#   link_modes.sh BIN_DIR
set -uo pipefail
BIN=$1
fail=0
expect() {
  local msg=$1; shift
  local err rc
  err=$(timeout 10 "$BIN/drl-link" --lcm memq:// "$@" 2>&1 > /dev/null); rc=$?
  if [ $rc -ne 2 ] || ! grep -qF -- "$msg" <<<"$err"; then
    echo "FAIL: drl-link $*: exit $rc: $err"; fail=1
  fi
}
expect "--policy does not apply in --mode onboard" --port /nonexistent --policy p.qtab
expect "--policy does not apply in --mode onboard" --port /nonexistent --mode onboard --policy p.qtab
expect "--wheels does not apply in --mode onboard" --port /nonexistent --wheels frame
expect "--reply-timeout does not apply in --mode host" --port /nonexistent --mode host \
    --policy p.qtab --reply-timeout 0.2
[ $fail -eq 0 ] && echo "link_modes OK"
exit $fail
