#!/usr/bin/env bash
# make bench: every benchmark in tools/bench.d/, in name order; each prints its own figures.
set -euo pipefail
usage() {
  cat <<'USAGE'
usage: tools/bench.sh [--list] [NAME ...]

Runs the speed benchmarks of tools/bench.d/ in name order (all of them, or only the NAMEs
given, e.g. 10-mcar3d 30-tracker), each printing its own figures. Needs the build: DRL_BUILD
(default build/) must hold bin/. Exit status 1 if any benchmark failed.

  --list       print the benchmark names and exit
  -h, --help   this text
USAGE
}
cd "$(dirname "$0")/.."
names=()
for b in tools/bench.d/*.sh; do [ -e "$b" ] && names+=("$(basename "$b" .sh)"); done
want=()
for a in "$@"; do
  case "$a" in
    -h|--help) usage; exit 0 ;;
    --list) printf '%s\n' "${names[@]}"; exit 0 ;;
    -*) echo "bench.sh: unknown option $a" >&2; usage >&2; exit 2 ;;
    *) found=0
       for n in "${names[@]}"; do [ "$n" = "$a" ] && found=1; done
       if [ $found = 0 ]; then
         echo "bench.sh: no benchmark '$a' (have: ${names[*]})" >&2; exit 2
       fi
       want+=("$a") ;;
  esac
done
[ ${#want[@]} -gt 0 ] || want=("${names[@]}")
: "${DRL_BUILD:=$PWD/build}"
export DRL_BUILD
status=0
for n in "${want[@]}"; do
  echo "== bench: $n"
  bash "tools/bench.d/$n.sh" || { echo "bench $n FAILED" >&2; status=1; }
done
exit $status
