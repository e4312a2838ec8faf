#!/usr/bin/env bash
# Coordinated DRL schemes: environment steps per second per core of DRL-CA, DRL-CA-Inc and
# DRL-Lenient against DRL-Independent on the 3-D mountain car (2 runs x 40 episodes on one
# thread each, the schemes interleaved three times, the best of the three kept, since the
# machine's load moves), and on dribbling (three agents x 17 actions). Target: each within
# 1.3x of DRL-Independent's steps per second.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${DRL_BUILD:-$PWD/build}/bin
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
rate() { sed -n 's/.*environment steps: [0-9]* (\([0-9]*\) steps\/s per core).*/\1/p' "$1"; }
for problem in mcar3d dribbling; do
  case $problem in
    mcar3d) args=(--runs 2 --episodes 40) ;;
    dribbling) args=(--runs 2 --episodes 60) ;;
  esac
  declare -A best=()
  for rep in 1 2 3; do
    for scheme in drl drl-ca drl-ca-inc drl-lenient; do
      "$bin/drl-train" --problem "$problem" --scheme "$scheme" "${args[@]}" --jobs 1 --quiet \
          --log "$tmp/x.lcmlog" --policy-dir "$tmp/p" > "$tmp/s.txt"
      r=$(rate "$tmp/s.txt")
      [ -z "${best[$scheme]:-}" ] || [ "$r" -gt "${best[$scheme]}" ] && best[$scheme]=$r
    done
  done
  for scheme in drl drl-ca drl-ca-inc drl-lenient; do
    awk -v p="$problem" -v s="$scheme" -v r="${best[$scheme]}" -v b="${best[drl]}" \
        'BEGIN { printf "coordination %-9s %-12s %8d steps/s per core  DRL-Independent / this %.3fx%s\n",
                 p, s, r, b / r, (b / r <= 1.3 ? "" : "  (over the 1.3x target)") }'
  done
  unset best
done
