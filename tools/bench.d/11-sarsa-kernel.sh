#!/usr/bin/env bash
# The dense SARSA(lambda) update kernel against the memory bound of its own data streams.
set -euo pipefail
"${DRL_BUILD:?}/bin/bench-sarsa" 20000
