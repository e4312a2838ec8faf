# Sourced by the scripts that run LCM over udpm:// (tools/bench.d/50-link.sh, 51-link-robot.sh,
# tests/link/link_flood_robot.sh): multicast never runs on the host's network, only in a
# private network namespace whose loopback carries it.
#
#   drl_netns_run SCRIPT [ARG ...]
# runs `bash -c SCRIPT` (with set -euo pipefail; ARGs are its $1, $2, ...) in a new network
# namespace: lo up, multicast on, 224.0.0.0/4 routed to it. Returns SCRIPT's status, or 125
# (and runs nothing) when this machine permits no such namespace (neither as root nor through
# a user namespace).

drl_netns_prefix() {
  if unshare --net true 2> /dev/null; then
    echo "unshare --net"
  elif unshare --net --map-root-user true 2> /dev/null; then
    echo "unshare --net --map-root-user"
  else
    return 1
  fi
}

drl_netns_run() {
  local ns script=$1
  shift
  ns=$(drl_netns_prefix) || return 125
  $ns bash -c 'set -euo pipefail
ip link set lo up; ip link set lo multicast on; ip route add 224.0.0.0/4 dev lo
'"$script" _ "$@"
}
