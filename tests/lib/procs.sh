# Helper processes of a test script (emulators, simulators, loggers): sourced by the scripts
# under tests/. A helper started in the background is recorded with procs_add PID; on every
# exit of the script, SIGINT and SIGTERM included, each recorded helper still running gets
# SIGTERM, SIGKILL if it has not ended 1 s later, and is waited for. A script that needs its
# own clean-up as well gives it to procs_on_exit instead of setting an EXIT trap.
PROCS_PIDS=()
PROCS_EXTRA=":"

procs_add() { PROCS_PIDS+=("$1"); }

# drops PID from the record (it has been waited for: its number may be reused)
procs_forget() {
  local keep=() p
  for p in "${PROCS_PIDS[@]}"; do [[ $p == "$1" ]] || keep+=("$p"); done
  PROCS_PIDS=("${keep[@]}")
}

# 0 while PID runs (a zombie, ended but not yet waited for, does not count)
procs_running() {
  local st
  st=$(sed 's/.*) //' "/proc/$1/stat" 2> /dev/null | cut -d' ' -f1) || return 1
  [[ -n $st && $st != Z ]]
}

# procs_stop PID: SIGTERM, SIGKILL after 1 s, then wait for it
procs_stop() {
  local pid=$1 i
  if procs_running "$pid"; then
    kill -TERM "$pid" 2> /dev/null || true
    for i in $(seq 20); do procs_running "$pid" || break; sleep 0.05; done
    procs_running "$pid" && kill -KILL "$pid" 2> /dev/null
  fi
  wait "$pid" 2> /dev/null || true
  procs_forget "$pid"
}

procs_stop_all() {
  local i
  local all=("${PROCS_PIDS[@]}")
  for ((i = ${#all[@]} - 1; i >= 0; i--)); do procs_stop "${all[i]}"; done
}

procs_on_exit() { PROCS_EXTRA=$1; }

trap 'procs_stop_all; eval "$PROCS_EXTRA"' EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
