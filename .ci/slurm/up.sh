#!/usr/bin/env bash
# Bring up a single-node SLURM cluster (munged + slurmctld + slurmd) on this root, no-systemd machine,
# so that CI can run the Snakemake DAG through the SLURM executor. Stop it with down.sh.
#
# Environment: SLURM_CI_STATE (state dir: PIDs, logs, spool; default /tmp/ergimit-slurm),
#              SLURM_UP_TIMEOUT (seconds to wait for the node to turn idle; default 120).
# Exit status: 0 when the node is idle; 1 with a message saying why when SLURM cannot be
# installed or does not come up (whatever this script started is stopped again).
set -euo pipefail

STATE=${SLURM_CI_STATE:-/tmp/ergimit-slurm}
TIMEOUT=${SLURM_UP_TIMEOUT:-120}
CONF=/etc/slurm/slurm.conf
MARKER="# written by ergimit .ci/slurm/up.sh"
PARTITION=main
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
NODE=$(hostname -s)
START=$(date +%s.%N)

say() { echo "slurm-up: $*"; }

fail() {
    echo "slurm-up: ERROR: $*" >&2
    for log in "$STATE"/log/*.log; do
        [ -s "$log" ] && { echo "--- last lines of $log" >&2; tail -n 15 "$log" >&2; }
    done
    SLURM_CI_STATE=$STATE bash "$HERE/down.sh" >&2 || true
    exit 1
}

alive() { [ -f "$STATE/$1.pid" ] && kill -0 "$(cat "$STATE/$1.pid")" 2>/dev/null; }

trap 'fail "command failed (up.sh line $LINENO)"' ERR

elapsed() { echo "$(date +%s.%N) $START" | awk '{printf "%.1f", $1 - $2}'; }

[ "$(id -u)" = 0 ] || { echo "slurm-up: ERROR: must run as root (installs packages, starts daemons)" >&2; exit 1; }

if alive munged && alive slurmctld && alive slurmd; then
    say "already up (PIDs in $STATE), nothing to do"
    exit 0
fi
case "$STATE" in /|/tmp|"") echo "slurm-up: ERROR: unsafe SLURM_CI_STATE '$STATE'" >&2; exit 1 ;; esac
# a half-started cluster from an earlier run: stop what it left before starting afresh
SLURM_CI_STATE=$STATE bash "$HERE/down.sh"

# --- packages: one apt-get update, then install only what is missing
missing=()
for pkg in slurmctld slurmd slurm-client munge; do
    dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
    say "installing ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >"$STATE.apt.log" 2>&1 \
        || { tail -n 20 "$STATE.apt.log" >&2; echo "slurm-up: ERROR: SLURM cannot be installed: apt-get update failed" >&2; exit 1; }
    apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge >>"$STATE.apt.log" 2>&1 \
        || { tail -n 20 "$STATE.apt.log" >&2; echo "slurm-up: ERROR: SLURM cannot be installed: apt-get install slurmctld slurmd slurm-client munge failed" >&2; exit 1; }
    say "installed in $(elapsed) s"
fi
for bin in munged slurmctld slurmd sinfo sbatch squeue; do
    command -v "$bin" >/dev/null || { echo "slurm-up: ERROR: SLURM cannot be installed: $bin not on PATH after install" >&2; exit 1; }
done

# --- fresh state dir (previous logs and job state are discarded)
rm -rf "$STATE"
mkdir -p "$STATE/log" "$STATE/spool/ctld" "$STATE/spool/d"

# --- munge: key, run dir, daemon as user munge (setpriv execs, so $! is munged itself)
[ -s /etc/munge/munge.key ] || mungekey --create --keyfile=/etc/munge/munge.key
chown munge:munge /etc/munge/munge.key && chmod 0400 /etc/munge/munge.key
install -d -o munge -g munge -m 0755 /run/munge
install -d -o munge -g munge -m 0700 /var/log/munge /var/lib/munge
touch "$STATE/log/munged.log" && chown munge:munge "$STATE/log/munged.log"
setpriv --reuid=munge --regid=munge --init-groups \
    munged --foreground --force --log-file="$STATE/log/munged.log" </dev/null >>"$STATE/log/munged.log" 2>&1 &
echo $! >"$STATE/munged.pid"
for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
munge -n 2>/dev/null | unmunge >/dev/null 2>&1 || fail "munged did not come up (munge -n | unmunge fails)"

# --- slurm.conf for one node; never overwrite a configuration this script did not write
if [ -e "$CONF" ] && ! grep -qF "$MARKER" "$CONF"; then
    fail "$CONF exists and was not written by this script; refusing to overwrite a real cluster's configuration"
fi
MEM_MB=$(awk '/^MemAvailable:/ {printf "%d", $2 / 1024 * 0.9}' /proc/meminfo)
mkdir -p /etc/slurm
cat >"$CONF" <<EOF
$MARKER ($(date -u +%FT%TZ)); a throwaway single-node CI cluster.
ClusterName=ergimit-ci
SlurmctldHost=$NODE(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
# squeue only sees jobs slurmctld still remembers; Snakemake polls with squeue (no accounting here).
MinJobAge=300
ReturnToService=2
StateSaveLocation=$STATE/spool/ctld
SlurmdSpoolDir=$STATE/spool/d
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=$MEM_MB State=UNKNOWN
PartitionName=$PARTITION Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF

# --- daemons in the foreground (-D), backgrounded here; PIDs kept for down.sh
slurmctld -D </dev/null >>"$STATE/log/slurmctld.out" 2>&1 &
echo $! >"$STATE/slurmctld.pid"
slurmd -D </dev/null >>"$STATE/log/slurmd.out" 2>&1 &
echo $! >"$STATE/slurmd.pid"

deadline=$(( $(date +%s) + TIMEOUT ))
state=""
while [ "$(date +%s)" -lt "$deadline" ]; do
    alive slurmctld || fail "slurmctld exited during start-up"
    alive slurmd || fail "slurmd exited during start-up"
    state=$(sinfo -h -n "$NODE" -o %t 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.5
done
[ "$state" = idle ] || fail "node $NODE not idle after ${TIMEOUT} s (state: '${state:-no answer}')"
say "node $NODE idle (CPUs=$(nproc), RealMemory=${MEM_MB} MB, partition $PARTITION) after $(elapsed) s"
