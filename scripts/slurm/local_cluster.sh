#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for trying the job-array scripts and for the test that runs them
# (tests/slurm_test.sh). Everything it writes (munge key, slurm.conf, state, spool, logs, pid files) is in DIR.
#   local_cluster.sh start DIR   writes DIR/slurm.conf, starts munged, slurmctld and slurmd, waits for the node to be idle
#   local_cluster.sh stop DIR    stops the three daemons by their pids
# Then point the client commands at it: export SLURM_CONF=DIR/slurm.conf.
# It runs as root (slurmd must) with the plugins that work without cgroups or an accounting database. On failure it
# prints the end of the daemons' logs and exits 1.
set -euo pipefail
action=${1:?usage: local_cluster.sh start|stop DIR}
dir=$(realpath -m "${2:?usage: local_cluster.sh start|stop DIR}")

log_tail() {
  for f in "$dir"/log/*.log; do [ -f "$f" ] && { echo "--- $f"; tail -n 15 "$f"; }; done >&2
}
die() { echo "local_cluster: $*" >&2; log_tail; exit 1; }
stop() {
  for name in slurmd slurmctld munged; do
    local pidfile="$dir/run/$name.pid"
    [ -f "$pidfile" ] || continue
    local pid; pid=$(cat "$pidfile")
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
    rm -f "$pidfile"
  done
}
# A TCP port nobody listens on, from a start point (bash's /dev/tcp: a refused connection means free).
free_port() {
  local p=$1
  while (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; do p=$((p + 1)); done
  echo "$p"
}

case "$action" in
stop) stop; exit 0 ;;
start) ;;
*) echo "usage: local_cluster.sh start|stop DIR" >&2; exit 2 ;;
esac

[ "$(id -u)" -eq 0 ] || die "must run as root (slurmd starts job steps as their user)"
for tool in munged slurmctld slurmd sinfo; do
  command -v "$tool" >/dev/null || die "$tool not found: install slurm-wlm and munge (scripts/setup.sh does)"
done
mkdir -p "$dir"/{run,log,state,spool,munge}
chmod 700 "$dir/munge"
host=$(hostname)
cpus=$(nproc)
mem_mb=$(awk '/MemTotal/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)
ctld_port=$(free_port $((20000 + $$ % 20000)))
slurmd_port=$(free_port $((ctld_port + 1)))

# munge: a fresh key of its own, its own socket, run as root (--force: munged refuses root otherwise).
dd if=/dev/urandom of="$dir/munge/munge.key" bs=1 count=1024 status=none
chmod 400 "$dir/munge/munge.key"
socket="$dir/munge/munge.socket"
munged --force --key-file="$dir/munge/munge.key" --socket="$socket" --pid-file="$dir/run/munged.pid" \
  --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munged.seed" 2>>"$dir/log/munged.log" ||
  die "munged did not start"

cat >"$dir/slurm.conf" <<CONF
# Written by scripts/slurm/local_cluster.sh: a one-node cluster on $host, run as root.
ClusterName=noisevo-local
SlurmctldHost=$host
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
# cred_expire: a job credential's lifetime, which is also how long a requeued job waits before it may start again
# (the default 120 s would make a requeue test wait two minutes; a job released sooner is killed, "credential
# revoked"). 10 s is ample for a one-node cluster.
AuthInfo=socket=$socket,cred_expire=10
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
SchedulerType=sched/backfill
# Pending jobs are looked at every 1-2 s (the defaults are 30 and 60 s).
SchedulerParameters=bf_interval=1,sched_interval=2
MinJobAge=600
KillWait=10
NodeName=$host NodeHostname=$host CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$dir/slurm.conf"

slurmctld -f "$SLURM_CONF" 2>>"$dir/log/slurmctld.log" || die "slurmctld did not start"
slurmd -f "$SLURM_CONF" 2>>"$dir/log/slurmd.log" || die "slurmd did not start"
for _ in $(seq 120); do
  state=$(sinfo -h -N -n "$host" -o '%t' 2>/dev/null || true)
  case "$state" in idle*) echo "local_cluster: $host idle, SLURM_CONF=$SLURM_CONF"; exit 0 ;; esac
  for name in slurmctld slurmd; do
    [ -f "$dir/run/$name.pid" ] && kill -0 "$(cat "$dir/run/$name.pid")" 2>/dev/null && continue
    [ "$_" -gt 5 ] && die "$name is not running"
  done
  sleep 0.5
done
die "the node did not become idle within 60 s (sinfo: ${state:-no answer})"
