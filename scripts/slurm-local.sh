#!/usr/bin/env bash
# A throwaway single-node Slurm on this machine, for the cluster tests and CI (no systemd needed).
#
#   scripts/slurm-local.sh start DIR   install Debian's Slurm if missing, write DIR/slurm.conf,
#                                      start munged (if it can run), slurmctld and slurmd with their
#                                      state, spool and logs under DIR; wait for an idle node.
#                                      Clients then need `SLURM_CONF=DIR/slurm.conf` (see DIR/env).
#   scripts/slurm-local.sh stop DIR    cancel every job of that cluster, stop the daemons it
#                                      started (by the pids in DIR/*.pid), leave DIR for the logs.
#
# Exit code 77 with a line `SKIPPED: ...` on stderr: Slurm cannot be installed or started here
# (not root without Slurm installed, no apt-get, a daemon does not come up).
set -uo pipefail

skip() { echo "SKIPPED: $*" >&2; exit 77; }

cmd=${1:-}
dir=${2:-}
[ -n "$cmd" ] && [ -n "$dir" ] || { echo "usage: $0 start|stop DIR" >&2; exit 2; }
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
conf=$dir/slurm.conf
export SLURM_CONF=$conf

install() {
    if command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v sbatch >/dev/null; then
        return 0
    fi
    [ "$(id -u)" = 0 ] || skip "Slurm is not installed and installing it needs root (apt-get install slurmctld slurmd slurm-client munge)"
    command -v apt-get >/dev/null || skip "Slurm is not installed and there is no apt-get to install it"
    echo "installing slurmctld slurmd slurm-client munge (apt-get)" >&2
    { apt-get -o DPkg::Lock::Timeout=120 update -qq && DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=120 install -y -qq --no-install-recommends \
        slurmctld slurmd slurm-client munge; } >"$dir/apt.log" 2>&1 \
        || skip "apt-get install of Slurm failed (see $dir/apt.log)"
}

# A free TCP port at or above $1.
free_port() {
    local p=$1
    while (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; do p=$((p + 1)); done
    echo "$p"
}

# Starts our own munged on a private socket; fails if munge cannot run here.
start_munge() {
    command -v munged >/dev/null && id munge >/dev/null 2>&1 || return 1
    local m=$dir/munge
    mkdir -p "$m" && chmod 755 "$m"  # munged wants its socket folder searchable by all
    if [ ! -s /etc/munge/munge.key ]; then return 1; fi
    cp /etc/munge/munge.key "$m/munge.key" && chmod 400 "$m/munge.key"
    chown -R munge: "$m" || return 1
    runuser -u munge -- munged --socket="$m/munge.socket" --key-file="$m/munge.key" \
        --pid-file="$m/munged.pid" --log-file="$m/munged.log" --seed-file="$m/munged.seed" \
        </dev/null >/dev/null 2>&1 || return 1
    for _ in $(seq 50); do
        [ -s "$m/munged.pid" ] && [ -S "$m/munge.socket" ] && { cp "$m/munged.pid" "$dir/munged.pid"; return 0; }
        sleep 0.1
    done
    return 1
}

write_conf() {
    local auth=$1 node ctld_port d_port
    node=$(hostname -s)
    ctld_port=$(free_port 16817)
    d_port=$(free_port $((ctld_port + 1)))
    mkdir -p "$dir/state" "$dir/spool"
    local authinfo=""
    [ "$auth" = munge ] && authinfo="AuthInfo=socket=$dir/munge/munge.socket"
    cat >"$conf" <<CONF
# Written by scripts/slurm-local.sh: a throwaway single-node cluster.
ClusterName=uqlocal
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/$auth
CredType=cred/$auth
$authinfo
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
# cores only: with memory as a resource too, each task would ask for the whole node's memory
SelectTypeParameters=CR_Core
SchedulerParameters=batch_sched_delay=0
MpiDefault=none
ReturnToService=2
KillWait=5
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
    echo "IgnoreSystemd=yes" >"$dir/cgroup.conf"
    echo "export SLURM_CONF=$conf" >"$dir/env"
}

wait_idle() {
    for _ in $(seq 100); do
        case "$(sinfo -h -o %T 2>/dev/null)" in
            idle*) return 0 ;;
        esac
        sleep 0.2
    done
    return 1
}

start() {
    install
    local auth=none
    if start_munge; then auth=munge; fi
    write_conf "$auth"
    slurmctld -c -f "$conf" </dev/null >>"$dir/slurmctld.out" 2>&1 || { stop; skip "slurmctld did not start (see $dir/slurmctld.log)"; }
    slurmd -f "$conf" </dev/null >>"$dir/slurmd.out" 2>&1 || { stop; skip "slurmd did not start (see $dir/slurmd.log)"; }
    wait_idle || { stop; skip "the node did not become idle within 20 s (see $dir/slurmctld.log, $dir/slurmd.log)"; }
    echo "slurm up: auth/$auth, SLURM_CONF=$conf" >&2
}

stop() {
    if [ -f "$conf" ] && command -v scancel >/dev/null; then
        timeout 10 scancel --full --quiet -u "$(id -un)" 2>/dev/null || true
    fi
    for name in slurmd slurmctld munged; do
        local f=$dir/$name.pid
        [ -s "$f" ] || continue
        local pid
        pid=$(cat "$f")
        kill "$pid" 2>/dev/null || true
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        kill -9 "$pid" 2>/dev/null || true
        rm -f "$f"
    done
}

case "$cmd" in
    start) start ;;
    stop) stop ;;
    *) echo "usage: $0 start|stop DIR" >&2; exit 2 ;;
esac
