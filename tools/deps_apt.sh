#!/bin/sh
# Installs the Debian packages of the list that are not installed yet (apt-get only when one is
# missing, so `make deps` is idempotent and quick on a set-up machine). Used by the Makefile's
# deps-* targets.
#   tools/deps_apt.sh [--no-daemons] LABEL PACKAGE...
# LABEL starts every line it prints. --no-daemons keeps the packages' system services from
# starting on install (a temporary /usr/sbin/policy-rc.d that answers 101, removed afterwards;
# tools/slurm-local.sh starts its own daemons).
set -u
usage() {
  cat << 'USAGE'
usage: tools/deps_apt.sh [--no-daemons] LABEL PACKAGE...

Installs those of the Debian packages that are not installed (apt-get update and install only
when one is missing); every line it prints starts with LABEL.

  --no-daemons   keep the packages' system services from starting on install
  -h, --help     this text
USAGE
}
guard_daemons=
case ${1:-} in
  -h | --help) usage; exit 0 ;;
  --no-daemons) guard_daemons=1; shift ;;
esac
case ${1:-} in
  -*) echo "deps_apt.sh: unknown option $1" >&2; usage >&2; exit 2 ;;
esac
if [ $# -lt 1 ]; then
  usage >&2
  exit 2
fi
label=$1
shift
missing=
for p in "$@"; do
  dpkg-query -W -f='${Status}\n' "$p" 2> /dev/null | grep -q '^install ok installed' ||
    missing="$missing $p"
done
if [ -z "$missing" ]; then
  echo "$label: Debian packages present"
  exit 0
fi
echo "$label: installing Debian packages:$missing"
guard=
if [ -n "$guard_daemons" ] && [ ! -e /usr/sbin/policy-rc.d ]; then
  printf '#!/bin/sh\nexit 101\n' > /usr/sbin/policy-rc.d && chmod +x /usr/sbin/policy-rc.d && guard=1
fi
export DEBIAN_FRONTEND=noninteractive
# shellcheck disable=SC2086 # the list is words
apt-get update -qq && apt-get install -y -qq --no-install-recommends $missing
rc=$?
[ -n "$guard" ] && rm -f /usr/sbin/policy-rc.d
exit $rc
