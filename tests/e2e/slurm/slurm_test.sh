#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# SPDX-FileCopyrightText: 2026 The sphocc authors
# Runs examples/slurm/submit.sh on a single-node Slurm started for the test, and checks that the
# assembled image is byte for byte the single-process render. Slurm (slurmctld, slurmd) and
# munged run from a temporary folder, on ports of their own, and are stopped on every exit path.
#
#   slurm_test.sh SPHOCC SOURCE_DIR WORK_DIR
set -euo pipefail
sphocc=$(realpath "$1")
src=$(realpath "$2")
work=$3
rm -rf "$work"
mkdir -p "$work"
work=$(realpath "$work")
tmp=$(mktemp -d /tmp/sphocc-slurm.XXXXXX)
pids=()

stop() {
    local status=$?
    for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
    for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
    if [ "$status" -ne 0 ]; then
        for log in "$tmp"/*.log "$work"/tiles-*/*.log; do
            [ -f "$log" ] && { echo "--- $log"; tail -n 20 "$log"; }
        done
    fi
    rm -rf "$tmp"
    exit "$status"
}
trap stop EXIT
trap 'exit 130' INT TERM

fail() { echo "slurm_test: $*" >&2; exit 1; }

# Two free TCP ports for slurmctld and slurmd.
read -r ctld_port slurmd_port < <(python3 -c '
import socket
socks = [socket.socket() for _ in range(2)]
for s in socks: s.bind(("127.0.0.1", 0))
print(*[s.getsockname()[1] for s in socks])')

# munge: a generated key, its own socket.
dd if=/dev/urandom of="$tmp/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge.key"
munged --foreground --force --key-file="$tmp/munge.key" --socket="$tmp/munge.sock" \
    --pid-file="$tmp/munged.pid" --seed-file="$tmp/munge.seed" --log-file="$tmp/munged.log" \
    >"$tmp/munged.out.log" 2>&1 &
pids+=($!)

host=$(hostname -s)
mkdir -p "$tmp/state" "$tmp/spool"
cat >"$tmp/slurm.conf" <<CONF
ClusterName=sphocctest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge.sock
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$tmp/slurm.conf"

# Wait for the munge socket, then start Slurm.
for _ in $(seq 50); do [ -S "$tmp/munge.sock" ] && break; sleep 0.1; done
[ -S "$tmp/munge.sock" ] || fail "munged did not start"
slurmctld -D -i -f "$SLURM_CONF" >"$tmp/slurmctld.out.log" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$tmp/slurmd.out.log" 2>&1 &
pids+=($!)
# Should this script be killed outright (a ctest timeout), a watcher stops the daemons.
(
    while kill -0 $$ 2>/dev/null; do sleep 1; done
    kill "${pids[@]}" 2>/dev/null
) &
pids+=($!)
ready=0
for _ in $(seq 300); do
    state=$(sinfo -h -n "$host" -o '%T' 2>/dev/null || true)
    case "$state" in idle*) ready=1; break ;; esac
    sleep 0.1
done
[ "$ready" = 1 ] || fail "the Slurm node did not become idle (state '${state:-none}')"

# The array of 4 tiles and the assemble job, then the same render in one process.
flags="--width 40 --height 30 --photons 40 --light-samples 8 --seed 5 --visibility spheres"
scene="$src/data/scenes/knot_in_box.json"
export XDG_CACHE_HOME="$work/cache"
job=$(SPHOCC="$sphocc" SBATCH_OPTS="--chdir=$work" "$src/examples/slurm/submit.sh" \
    "$scene" "$work/slurm.exr" 4 $flags)
for _ in $(seq 1200); do
    [ -z "$(squeue -h 2>/dev/null)" ] && break
    sleep 0.1
done
[ -z "$(squeue -h)" ] || fail "jobs still queued or running after 120 s: $(squeue -h)"
[ -f "$work/slurm.exr" ] || fail "the assemble job (id $job) wrote no image"
"$sphocc" -q render "$scene" -o "$work/single.exr" $flags
cmp "$work/slurm.exr" "$work/single.exr" || fail "the Slurm image differs from the single render"
python3 -c 'import json, sys; s = json.load(open(sys.argv[1])); assert s["tiles"] == 4, s' \
    "$work/slurm.stats.json" || fail "the merged stats do not count 4 tiles"
echo "slurm_test: 4 array tasks and the assemble job match the single-process render"
