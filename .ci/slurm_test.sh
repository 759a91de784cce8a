#!/usr/bin/env bash
# Sharded study on a real single-node Slurm: starts munged, slurmctld and slurmd on localhost
# (all state and config in a temporary folder), submits the elbow cable grid as a 4-task job
# array plus the dependent merge job with the driver script of `sinew study slurm`, waits for
# them, and checks that the merged results.csv and best.toml equal an unsharded run's byte for
# byte. Every daemon is stopped by its pid at exit. Needs root (apt-get, daemons as root) and
# `cargo build --release` first. Installs slurm-wlm and munge with apt-get if they are missing.
#
#   .ci/slurm_test.sh            # SINEW_SLURM_TIMEOUT=<s> (default 90) bounds the wait for the jobs
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
ROOT=$PWD
SINEW="$ROOT/target/release/sinew"
STUDY="$ROOT/examples/studies/elbow_cable_grid.toml"
SHARDS=4
TIMEOUT=${SINEW_SLURM_TIMEOUT:-90}
T0=$SECONDS

say() { echo "== slurm_test: $*"; }
die() { echo "FAIL slurm_test: $*" >&2; exit 1; }

[ -x "$SINEW" ] || die "$SINEW not found: run 'cargo build --release' first"
[ "$(id -u)" = 0 ] || die "must run as root (installs packages, runs slurmctld/slurmd/munged as root)"

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v sbatch >/dev/null \
    || ! command -v munged >/dev/null; then
    say "installing slurm-wlm munge"
    # Keep the packages' scripts from starting system munged/slurmctld/slurmd services: this
    # script runs its own daemons and must leave none behind.
    policy=
    if [ ! -e /usr/sbin/policy-rc.d ]; then
        printf '#!/bin/sh\nexit 101\n' >/usr/sbin/policy-rc.d && chmod 755 /usr/sbin/policy-rc.d && policy=1
    fi
    rc=0
    { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null; } || rc=$?
    [ -z "$policy" ] || rm -f /usr/sbin/policy-rc.d
    [ "$rc" = 0 ] || die "apt-get install slurm-wlm munge failed ($rc)"
fi
MUNGED=$(command -v munged || echo /usr/sbin/munged)
SLURMCTLD=$(command -v slurmctld)
SLURMD=$(command -v slurmd)

W=
PIDS=()
STEPD_BEFORE=" $(pgrep -x slurmstepd | tr '\n' ' ' || true) "
cleanup() {
    local rc=$?
    set +e
    # Job step daemons (slurmstepd) started for our jobs: not killed, only waited for below.
    local stepd=() p
    for p in $(pgrep -x slurmstepd); do [[ "$STEPD_BEFORE" == *" $p "* ]] || stepd+=("$p"); done
    # Stop the daemons we started, newest first, by pid; escalate to SIGKILL after 10 s.
    for ((k = ${#PIDS[@]} - 1; k >= 0; k--)); do
        kill -TERM "${PIDS[k]}" 2>/dev/null
    done
    for ((k = ${#PIDS[@]} - 1; k >= 0; k--)); do
        for _ in $(seq 1 100); do kill -0 "${PIDS[k]}" 2>/dev/null || break; sleep 0.1; done
        kill -KILL "${PIDS[k]}" 2>/dev/null
        wait "${PIDS[k]}" 2>/dev/null
    done
    for p in "${stepd[@]}"; do
        for _ in $(seq 1 100); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    done
    if [ "$rc" != 0 ] && [ -n "$W" ]; then
        for f in "$W"/log/* "$W"/out/logs/*; do
            [ -f "$f" ] && { echo "---- $f" >&2; tail -n 30 "$f" >&2; }
        done
    fi
    [ -n "$W" ] && rm -rf "$W"
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
W=$(mktemp -d "${TMPDIR:-/tmp}/sinew-slurm.XXXXXX")
chmod 711 "$W"

mkdir -p "$W"/{spool/ctld,spool/d,log,munge,out}
chmod 711 "$W/munge"  # munged requires execute permission for all on the socket folder

# munge with a fresh key and its own socket.
dd if=/dev/urandom of="$W/munge/munge.key" bs=1024 count=1 status=none
chmod 600 "$W/munge/munge.key"
"$MUNGED" -F --key-file="$W/munge/munge.key" --socket="$W/munge/munge.socket" \
    --pid-file="$W/munge/munged.pid" --log-file="$W/log/munged.log" --seed-file="$W/munge/munged.seed" \
    >"$W/log/munged.out" 2>&1 &
PIDS+=($!)
for _ in $(seq 1 50); do [ -S "$W/munge/munge.socket" ] && break; sleep 0.1; done
[ -S "$W/munge/munge.socket" ] || die "munged did not start"

# Free-ish ports for this run (override with SINEW_SLURM_PORT).
PORT=${SINEW_SLURM_PORT:-$((20000 + RANDOM % 20000))}
# The node's real layout (CPUs, sockets, cores, threads, memory), under the node name localhost.
NODE=$("$SLURMD" -C 2>/dev/null | head -n 1 | sed -e 's/^NodeName=[^ ]*/NodeName=localhost/')
case "$NODE" in NodeName=localhost*CPUs=*) ;; *) NODE="NodeName=localhost CPUs=$(nproc)" ;; esac
cat >"$W/slurm.conf" <<CONF
ClusterName=sinewci
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$W/munge/munge.socket
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
StateSaveLocation=$W/spool/ctld
SlurmdSpoolDir=$W/spool/d
SlurmctldPidFile=$W/slurmctld.pid
SlurmdPidFile=$W/slurmd.pid
SlurmctldLogFile=$W/log/slurmctld.log
SlurmdLogFile=$W/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MailProg=/bin/true
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
DependencyParameters=kill_invalid_depend
MinJobAge=600
$NODE State=UNKNOWN
PartitionName=ci Nodes=localhost Default=YES MaxTime=10 State=UP
CONF
export SLURM_CONF="$W/slurm.conf"
unset SLURM_ARRAY_TASK_ID SLURM_ARRAY_TASK_COUNT SLURM_JOB_ID

# Foreground daemons in the background, so that $! is their pid.
"$SLURMCTLD" -D -i -f "$SLURM_CONF" >"$W/log/slurmctld.out" 2>&1 &
PIDS+=($!)
"$SLURMD" -D -N localhost -f "$SLURM_CONF" >"$W/log/slurmd.out" 2>&1 &
PIDS+=($!)
up=
for _ in $(seq 1 60); do
    if sinfo -h -o %T 2>/dev/null | grep -qx idle; then up=1; break; fi
    sleep 0.5
done
[ -n "$up" ] || die "the node did not become idle: $(sinfo -h -o '%T %E' 2>&1)"
say "slurm up on localhost:$PORT ($(sinfo -h -o '%c CPUs, %T'))"

say "unsharded run"
"$SINEW" study "$STUDY" --out "$W/single" >/dev/null

say "submitting $SHARDS-task array + merge job (sinew study slurm)"
"$SINEW" study slurm "$STUDY" --shards "$SHARDS" --out "$W/out" >"$W/submit.sh"
SINEW="$SINEW" bash "$W/submit.sh"
# shellcheck disable=SC1091
. "$W/out/slurm_jobs.env"
[ -n "${ARRAY_JOB:-}" ] && [ -n "${MERGE_JOB:-}" ] || die "the driver script did not report job ids"

state() { scontrol -o show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2 | sort -u | tr '\n' ' '; }
deadline=$((SECONDS + TIMEOUT))
while :; do
    ms=$(state "$MERGE_JOB")
    case "$ms" in
        "COMPLETED ") break ;;
        *FAILED* | *CANCELLED* | *TIMEOUT* | *NODE_FAIL* | *OUT_OF_MEMORY* | *BOOT_FAIL* | *DEADLINE*)
            die "merge job $MERGE_JOB ended $ms(array job $ARRAY_JOB: $(state "$ARRAY_JOB"))" ;;
    esac
    [ "$SECONDS" -lt "$deadline" ] || die "timeout after ${TIMEOUT}s: merge job $ms, array job $(state "$ARRAY_JOB")"
    sleep 0.5
done
as=$(state "$ARRAY_JOB")
[ "$as" = "COMPLETED " ] || die "array job $ARRAY_JOB: $as"
say "jobs completed (array $ARRAY_JOB: $as; merge $MERGE_JOB: $ms)"

for i in $(seq 0 $((SHARDS - 1))); do
    grep -q "\"shard\": $i," "$W/out/shard_$i/shard.json" && grep -q "\"shards\": $SHARDS," "$W/out/shard_$i/shard.json" \
        || die "shard_$i/shard.json does not say shard $i of $SHARDS"
done
for f in results.csv best.toml study.toml series_flexion.json; do
    cmp "$W/single/$f" "$W/out/merged/$f" || die "merged $f differs from the unsharded run's"
done
say "merged results.csv ($(($(wc -l <"$W/out/merged/results.csv") - 1)) designs), best.toml and series equal the unsharded run's"
echo "SLURM OK: $SHARDS shards merged, byte-identical to the unsharded run ($((SECONDS - T0)) s)"
