#!/usr/bin/env bash
# slurm-local.sh: a real single-node Slurm cluster on this machine (Debian's slurmctld, slurmd
# and munge), for the tests of drl-sweep's slurm backend and for trying the cluster path.
#
#   tools/slurm-local.sh up       start munged, slurmctld and slurmd (idempotent)
#   tools/slurm-local.sh status   what runs, and the node's state
#   tools/slurm-local.sh env      the line to eval so sbatch/squeue talk to this cluster
#   tools/slurm-local.sh down     stop the daemons this script started (by their pid files)
#
# Everything (configuration, munge key and socket, state, spool, logs, pid files) lives in
# SLURM_LOCAL_DIR (default /tmp/drl-slurm-$UID); nothing in /etc is touched and no system
# daemon is started. Ports: SLURM_LOCAL_PORT and the next one (default 6817, 6818). The
# packages: `make deps-slurm`. Inside a private network namespace where 127.0.0.1 is the only
# IPv4 address, Slurm cannot resolve it (glibc's AI_ADDRCONFIG): `up` then adds 127.0.0.2 to lo.
set -euo pipefail

DIR=${SLURM_LOCAL_DIR:-/tmp/drl-slurm-$(id -u)}
PORT=${SLURM_LOCAL_PORT:-6817}
HOST=$(uname -n)
HOST=${HOST%%.*}
CONF=$DIR/slurm.conf
ME=$(id -un)

usage() {
  cat << 'USAGE'
usage: tools/slurm-local.sh up|down|status|env

A one-node Slurm cluster on this machine (slurmctld, slurmd, munge from Debian), everything
under SLURM_LOCAL_DIR (default /tmp/drl-slurm-$UID), ports SLURM_LOCAL_PORT and the next
(default 6817, 6818).

  up       start munged, slurmctld and slurmd (idempotent); waits for an idle node
  down     stop the daemons this script started (by their pid files)
  status   which daemons run, and the node's state (exit 3 if not all run)
  env      prints the line to eval so sbatch/squeue/sinfo talk to this cluster
  -h, --help   this text
USAGE
}

need() {
  local missing=()
  for p in munged slurmctld slurmd sbatch scontrol sinfo; do
    command -v "$p" > /dev/null 2>&1 || [ -x "/usr/sbin/$p" ] || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "slurm-local: missing ${missing[*]}: install the packages with 'make deps-slurm'" \
         "(slurmctld slurmd slurm-client munge)" >&2
    exit 1
  fi
}

alive() { # pidfile -> 0 if that process runs (a daemon may remove its file as it exits)
  local pid
  pid=$(cat "$1" 2> /dev/null) && [ -n "$pid" ] && kill -0 "$pid" 2> /dev/null
}

write_conf() {
  local node
  node=$(SLURM_CONF=/dev/null /usr/sbin/slurmd -C | head -1 | sed 's/^NodeName=[^ ]* //')
  cat > "$CONF" << EOF
# Written by tools/slurm-local.sh: a one-node cluster under $DIR.
ClusterName=drl-local
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=$ME
SlurmdUser=$ME
AuthType=auth/munge
AuthInfo=socket=$DIR/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/run/slurmctld.pid
SlurmdPidFile=$DIR/run/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=512
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MailProg=/bin/true
ReturnToService=2
MaxArraySize=100000
MinJobAge=60
SchedulerParameters=batch_sched_delay=0
DependencyParameters=kill_invalid_depend
NodeName=$HOST NodeAddr=127.0.0.1 $node State=UNKNOWN
PartitionName=local Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
}

up() {
  need
  mkdir -p "$DIR"/{munge,state,spool,run,log}
  chmod 0755 "$DIR" "$DIR/munge"
  if ! getent ahostsv4 127.0.0.1 > /dev/null 2>&1; then
    # only IPv4 address is 127.0.0.1 (a private namespace): give Slurm a second one
    ip addr add 127.0.0.2/8 dev lo 2> /dev/null || true
  fi
  if ! alive "$DIR/run/munged.pid"; then
    if [ ! -s "$DIR/munge/munge.key" ]; then
      (umask 077; dd if=/dev/urandom of="$DIR/munge/munge.key" bs=1024 count=1 status=none)
    fi
    chmod 0600 "$DIR/munge/munge.key"
    /usr/sbin/munged --socket="$DIR/munge/munge.socket" --key-file="$DIR/munge/munge.key" \
        --pid-file="$DIR/run/munged.pid" --log-file="$DIR/log/munged.log" \
        --seed-file="$DIR/munge/munged.seed" --force
  fi
  write_conf
  export SLURM_CONF=$CONF
  if ! alive "$DIR/run/slurmctld.pid"; then
    /usr/sbin/slurmctld -f "$CONF"
  fi
  if ! alive "$DIR/run/slurmd.pid"; then
    /usr/sbin/slurmd -f "$CONF" -N "$HOST"
  fi
  local i state=""
  for i in $(seq 1 100); do
    if scontrol ping 2> /dev/null | grep -q "is UP"; then
      state=$(sinfo -h -n "$HOST" -o %T 2> /dev/null | head -1)
      case $state in idle|mixed|allocated) break ;; esac
    fi
    sleep 0.1
  done
  case $state in
    idle|mixed|allocated) echo "slurm-local: up: node $HOST $state (SLURM_CONF=$CONF)" ;;
    *) echo "slurm-local: the node did not come up (state '${state:-none}'); logs in $DIR/log" >&2
       exit 1 ;;
  esac
}

down() {
  local d p pid any=0
  for d in slurmd slurmctld munged; do
    p=$DIR/run/$d.pid
    if alive "$p"; then
      pid=$(cat "$p")
      kill "$pid" 2> /dev/null || true
      any=1
      for _ in $(seq 1 20); do kill -0 "$pid" 2> /dev/null || break; sleep 0.05; done
      if kill -0 "$pid" 2> /dev/null; then # 1 s after SIGTERM: SIGKILL, and wait for it
        kill -9 "$pid" 2> /dev/null || true
        for _ in $(seq 1 20); do kill -0 "$pid" 2> /dev/null || break; sleep 0.05; done
      fi
    fi
    rm -f "$p"
  done
  [ $any = 1 ] && echo "slurm-local: down ($DIR)" || echo "slurm-local: was not running ($DIR)"
}

status() {
  local d rc=0
  for d in munged slurmctld slurmd; do
    if alive "$DIR/run/$d.pid"; then echo "$d: running (pid $(cat "$DIR/run/$d.pid"))"
    else echo "$d: stopped"; rc=3; fi
  done
  if [ $rc = 0 ]; then
    SLURM_CONF=$CONF scontrol ping | sed 's/^/scontrol: /'
    SLURM_CONF=$CONF sinfo -h -o "node %N: %T, %c CPUs, partition %P"
  fi
  return $rc
}

case ${1:-} in
  up) up ;;
  down) down ;;
  status) status ;;
  env) echo "export SLURM_CONF=$CONF" ;;
  -h|--help|help) usage ;;
  *) echo "slurm-local.sh: unknown command '${1:-}'" >&2; usage >&2; exit 2 ;;
esac
