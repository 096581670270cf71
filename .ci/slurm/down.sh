#!/usr/bin/env bash
# Stop the single-node SLURM cluster that up.sh started: cancel its jobs, then stop exactly the
# PIDs recorded in the state dir (slurmd, slurmctld, munged) and remove their PID files.
# Idempotent: with nothing recorded it says so and exits 0. Environment: SLURM_CI_STATE as up.sh.
set -uo pipefail

STATE=${SLURM_CI_STATE:-/tmp/ergimit-slurm}

say() { echo "slurm-down: $*"; }

# PID recorded for daemon $1 if that process is still alive and still that program (PIDs get reused).
ours() {
    local f="$STATE/$1.pid" pid
    [ -f "$f" ] || return 1
    pid=$(cat "$f")
    [ -n "$pid" ] && [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$1" ] && echo "$pid"
}

stop() {
    local name=$1 pid
    if pid=$(ours "$name"); then
        kill -TERM "$pid" 2>/dev/null
        for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        if kill -0 "$pid" 2>/dev/null; then
            say "$name ($pid) ignored SIGTERM for 10 s, sending SIGKILL"
            kill -KILL "$pid" 2>/dev/null
        fi
        say "stopped $name ($pid)"
    fi
    rm -f "$STATE/$name.pid"
}

if ! ours slurmctld >/dev/null && ! ours slurmd >/dev/null && ! ours munged >/dev/null; then
    say "nothing of ours running"
else
    if ours slurmctld >/dev/null; then
        ids=$(squeue -h -o %A 2>/dev/null | tr '\n' ' ')
        if [ -n "${ids// /}" ]; then
            say "cancelling jobs still known to slurmctld: $ids"
            # shellcheck disable=SC2086
            scancel $ids 2>/dev/null
            for _ in $(seq 50); do [ -z "$(squeue -h -t R,CG -o %A 2>/dev/null)" ] && break; sleep 0.2; done
        fi
    fi
    stop slurmd
    stop slurmctld
    stop munged
fi
rm -f "$STATE"/*.pid /run/slurmctld.pid /run/slurmd.pid
# Without slurmctld, `scontrol show config` (which the Snakemake SLURM plugin runs whenever any
# snakemake command starts) hangs ~10 s while a slurm.conf exists; up.sh writes it afresh anyway.
grep -qsF "# written by ergimit .ci/slurm/up.sh" /etc/slurm/slurm.conf && rm -f /etc/slurm/slurm.conf
pgrep -x munged >/dev/null || rm -f /run/munge/munged.pid
leftover=$(pgrep -x slurmstepd | tr '\n' ' ')
[ -n "$leftover" ] && say "WARNING: slurmstepd processes still running: $leftover"
exit 0
