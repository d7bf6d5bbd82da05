#!/usr/bin/env bash
# A single-node Slurm for the tests (tests/it/slurm.rs), as ../shared/research/pipeline-peers.md
# section 3 records it for this machine kind (root, no systemd).
#
#   .ci/slurm.sh install        Debian's slurmctld slurmd slurm-client munge, if missing
#   .ci/slurm.sh start DIR      writes DIR/slurm.conf, starts munged, slurmctld, slurmd; waits
#                               until the node is idle; prints `export SLURM_CONF=DIR/slurm.conf`
#   .ci/slurm.sh stop DIR       stops the daemons it started, by PID
#   .ci/slurm.sh remove DIR     removes a stopped Slurm's DIR
set -euo pipefail

sudo=""
if [ "$(id -u)" != 0 ]; then sudo="sudo"; fi

case "${1:-}" in
install)
  if ! command -v sbatch >/dev/null 2>&1 || ! command -v slurmctld >/dev/null 2>&1; then
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
      slurmctld slurmd slurm-client munge >/dev/null
  fi
  ;;
start)
  if pgrep -x slurmctld >/dev/null; then
    echo "a slurmctld runs already (PID $(pgrep -x slurmctld | head -1)): stop it first" >&2
    exit 1
  fi
  dir="$(realpath -m "$2")"
  mkdir -p "$dir/state" "$dir/spool"
  host="$(hostname -s)"
  # More CPUs than the machine has: the test stages are short and mostly start-up, and Slurm
  # hands out CPUs, not time (config_overrides lets slurmd accept the count).
  cpus="${EDEM_SLURM_CPUS:-8}"
  cat >"$dir/slurm.conf" <<EOF
ClusterName=edemtest
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SlurmdParameters=config_overrides
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
SchedulerParameters=defer_batch=0
MinJobAge=600
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=4000 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
  $sudo mkdir -p /run/munge
  $sudo chown munge:munge /run/munge
  if ! pgrep -x munged >/dev/null; then
    $sudo runuser -u munge -- /usr/sbin/munged
    # started here: stopped here too
    touch "$dir/munged.ours"
  fi
  for _ in $(seq 1 50); do
    if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then break; fi
    sleep 0.1
  done
  if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    echo "munged does not answer; its log:" >&2
    tail -n 5 /var/log/munge/munged.log >&2 || true
    exit 1
  fi
  export SLURM_CONF="$dir/slurm.conf"
  $sudo env SLURM_CONF="$SLURM_CONF" /usr/sbin/slurmctld
  $sudo env SLURM_CONF="$SLURM_CONF" /usr/sbin/slurmd
  for _ in $(seq 1 100); do
    if sinfo -h -o %t 2>/dev/null | grep -q idle; then
      echo "export SLURM_CONF=$SLURM_CONF"
      exit 0
    fi
    sleep 0.2
  done
  echo "slurm did not come up; its logs:" >&2
  tail -n 20 "$dir/slurmctld.log" "$dir/slurmd.log" >&2 || true
  "$0" stop "$dir"
  exit 1
  ;;
stop)
  dir="$(realpath -m "$2")"
  for daemon in slurmd slurmctld; do
    if [ -f "$dir/$daemon.pid" ]; then
      $sudo kill "$(cat "$dir/$daemon.pid")" 2>/dev/null || true
    fi
  done
  if [ -f "$dir/munged.ours" ] && [ -f /run/munge/munged.pid ]; then
    $sudo kill "$(cat /run/munge/munged.pid)" 2>/dev/null || true
  fi
  # wait until they are gone, so that a next start finds their ports and sockets free
  for _ in $(seq 1 50); do
    if ! pgrep -x slurmctld >/dev/null && ! pgrep -x slurmd >/dev/null \
      && { [ ! -f "$dir/munged.ours" ] || ! pgrep -x munged >/dev/null; }; then
      break
    fi
    sleep 0.1
  done
  ;;
remove)
  # a stopped Slurm's directory (the daemons wrote part of it as root)
  $sudo rm -rf "$(realpath -m "$2")"
  ;;
*)
  echo "usage: $0 install | start DIR | stop DIR | remove DIR" >&2
  exit 2
  ;;
esac
