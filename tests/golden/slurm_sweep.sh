#!/usr/bin/env bash
# `grugsim sweep --backend slurm` against a real single-node Slurm cluster that
# this test starts itself (private munged, slurmctld and slurmd, config, state,
# spool and logs in the work folder; all killed on exit). Checks:
#   1. a 4-point sweep through one job array: every point folder exactly once,
#      one ok row per point, results.csv byte-identical to the local backend's;
#   2. one point folder deleted: a re-run resubmits only that point;
#   3. --no-wait on a held array, scancel: a re-run resubmits only the unfinished points;
#   4. --no-wait on a held array, then a re-run: it waits for that job (no second
#      submission) and aggregates once the job is released;
#   5. --slurm-max-array 2: the points go in successive arrays, same results.
# Installs Slurm with apt-get when missing; prints "SKIP: slurm not installable:
# <reason>" and exits 77 when that is impossible.
# Usage: slurm_sweep.sh GRUGSIM SOURCE_DIR [WORK_DIR]
set -euo pipefail
grugsim=$(realpath "$1")
src=$(realpath "$2")
work=${3:-$(mktemp -d)}
SKIP=77
t0=$SECONDS

fail() { echo "FAIL: $*"; exit 1; }
skip() { echo "SKIP: slurm not installable: $*"; exit $SKIP; }

# --- Slurm itself ----------------------------------------------------------------
have_slurm() {
    local c
    for c in slurmctld slurmd sbatch squeue sinfo scancel scontrol munged; do
        command -v "$c" > /dev/null 2>&1 || return 1
    done
}
if ! have_slurm; then
    [ "$(id -u)" -eq 0 ] || skip "not root, and slurmctld/slurmd/slurm-client/munge are not all installed"
    command -v apt-get > /dev/null 2>&1 || skip "no apt-get on this machine"
    echo "installing Slurm (slurmctld slurmd slurm-client munge) with apt-get"
    mkdir -p "$work"
    pkgs=(slurmctld slurmd slurm-client munge)
    if ! DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${pkgs[@]}" \
        > "$work/apt.log" 2>&1; then
        DEBIAN_FRONTEND=noninteractive apt-get update > "$work/apt.log" 2>&1 || true
        DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${pkgs[@]}" \
            >> "$work/apt.log" 2>&1 || skip "apt-get install ${pkgs[*]} failed: $(tail -n 1 "$work/apt.log")"
    fi
    have_slurm || skip "apt-get installed the packages but a Slurm command is still missing"
fi

rm -rf "$work/cluster" "$work/s" "$work/l"
c=$work/cluster
mkdir -p "$c/munge" "$c/state" "$c/spool" "$c/log"
chmod 711 "$c/munge"
host=$(hostname -s)
user=$(id -un)
cpus=$(slurmd -C 2> /dev/null | sed -n 's/.*CPUs=\([0-9]*\).*/\1/p' | head -n 1)
cpus=${cpus:-2}
# Ports of our own, away from a system Slurm's 6817/6818.
port_free() { ! (exec 3<> "/dev/tcp/127.0.0.1/$1") 2> /dev/null; }
port=$((20000 + ($$ % 4000) * 2))
while ! port_free "$port" || ! port_free $((port + 1)); do port=$((port + 2)); done

dd if=/dev/urandom of="$c/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$c/munge/munge.key"
sock=$c/munge/munge.sock
cat > "$c/slurm.conf" << EOF
ClusterName=grugtest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$sock
CredType=cred/munge
SlurmUser=$user
SlurmdUser=$user
StateSaveLocation=$c/state
SlurmdSpoolDir=$c/spool
SlurmctldPidFile=$c/slurmctld.pid
SlurmdPidFile=$c/slurmd.pid
SlurmctldLogFile=$c/log/slurmctld.log
SlurmdLogFile=$c/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/builtin
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$c/slurm.conf

munged_pid="" ctld_pid="" slurmd_pid="" runner=""
cleanup() {
    set +e
    [ -n "$runner" ] && kill "$runner" 2> /dev/null
    if [ -n "$ctld_pid" ] && kill -0 "$ctld_pid" 2> /dev/null; then
        scancel --user="$user" > /dev/null 2>&1
        for _ in $(seq 1 50); do
            [ -z "$(squeue -h -o %i 2> /dev/null)" ] && break
            sleep 0.2
        done
    fi
    for p in $slurmd_pid $ctld_pid; do kill "$p" 2> /dev/null; done
    for p in $slurmd_pid $ctld_pid; do wait "$p" 2> /dev/null; done
    [ -n "$munged_pid" ] && kill "$munged_pid" 2> /dev/null && wait "$munged_pid" 2> /dev/null
}
trap cleanup EXIT

munged -F --force --socket="$sock" --key-file="$c/munge/munge.key" --pid-file="$c/munge/munged.pid" \
    --seed-file="$c/munge/munged.seed" --log-file="$c/log/munged.log" > "$c/log/munged.out" 2>&1 &
munged_pid=$!
for _ in $(seq 1 50); do [ -S "$sock" ] && break; sleep 0.1; done
[ -S "$sock" ] || { cat "$c/log/munged.out"; fail "munged did not start"; }
slurmctld -D -f "$SLURM_CONF" > "$c/log/slurmctld.out" 2>&1 &
ctld_pid=$!
slurmd -D -f "$SLURM_CONF" > "$c/log/slurmd.out" 2>&1 &
slurmd_pid=$!
state=""
for _ in $(seq 1 120); do
    state=$(sinfo -h -N -o %T 2> /dev/null | head -n 1 || true)
    [ "$state" = idle ] && break
    kill -0 "$ctld_pid" 2> /dev/null && kill -0 "$slurmd_pid" 2> /dev/null || break
    sleep 0.5
done
if [ "$state" != idle ]; then
    tail -n 20 "$c/log/slurmctld.out" "$c/log/slurmd.out"
    fail "the node did not become idle (state '$state')"
fi
echo "slurm cluster up: node $host ($cpus CPUs) idle, ports $port/$((port + 1)) ($((SECONDS - t0)) s)"

# --- The sweep -----------------------------------------------------------------
cat > "$work/spec.toml" << TOML
base = "$src/configs/baseline.toml"
[[axis]]
key = "core.count"
values = [1, 2, 4, 8]
[set]
"run.mode" = "lt"
"workload.width" = 64
"workload.height" = 64
TOML
ids=$("$grugsim" sweep "$work/spec.toml" --dry-run | tail -n +2 | awk '{print $1}')
total=$(echo "$ids" | wc -l)
echo "points: $total"

# run LOG CMD...: CMD's output into LOG; on a non-zero exit, show LOG and fail.
run() {
    local log=$1 rc=0
    shift
    "$@" > "$log" 2>&1 || rc=$?
    [ "$rc" -eq 0 ] || { cat "$log"; fail "exit $rc: $*"; }
}
slurm_sweep() { "$grugsim" sweep "$work/spec.toml" --out "$work/s" --backend slurm --slurm-poll 0.5 "$@"; }
lines() { grep -c . "$1" || true; }
# Every point folder exactly once, nothing else in points/, one ok row per point.
check_complete() {
    local id n
    for id in $ids; do
        n=$(find "$work/s/points" -mindepth 1 -maxdepth 1 -name "$id*" | wc -l)
        [ "$n" -eq 1 ] && [ -f "$work/s/points/$id/stats.json" ] || fail "$1: point $id present $n times"
    done
    n=$(find "$work/s/points" -mindepth 1 -maxdepth 1 | wc -l)
    [ "$n" -eq "$total" ] || fail "$1: $n entries in points/, expected $total"
    n=$(tail -n +2 "$work/s/results.csv" | grep -c ',ok,' || true)
    [ "$n" -eq "$total" ] && [ "$(lines "$work/s/results.csv")" -eq $((total + 1)) ] ||
        fail "$1: results.csv has $n ok rows, expected $total"
    cmp "$work/s/results.csv" "$work/l/results.csv" || fail "$1: results.csv differs from the local backend's"
}
declare -A stamp
take_stamps() {
    stamp=()
    local d
    for d in $(find "$work/s/points" -mindepth 1 -maxdepth 1 -type d); do
        stamp[$(basename "$d")]=$(stat -c %Y.%i "$d/stats.json")
    done
}
# Points that existed at take_stamps were not run again.
check_stamps() {
    local id
    for id in "${!stamp[@]}"; do
        [ "${stamp[$id]}" = "$(stat -c %Y.%i "$work/s/points/$id/stats.json")" ] || fail "$1: finished point $id was run again"
    done
}
job_gone() {
    for _ in $(seq 1 100); do
        [ -z "$(squeue -h -j "$1" -o %i 2> /dev/null)" ] && return 0
        sleep 0.2
    done
    return 1
}

# 1. The whole sweep through one job array (-j 2: at most 2 tasks at once).
t=$SECONDS
run "$work/slurm1.log" slurm_sweep -j 2
grep -q "submitted Slurm job array" "$work/slurm1.log" || { cat "$work/slurm1.log"; fail "no job array submitted"; }
[ "$(lines "$work/s/slurm/points.txt")" -eq "$total" ] || fail "points.txt should list all $total points"
[ -f "$work/s/slurm/sweep.sbatch" ] || fail "no sweep.sbatch"
job1=$(cat "$work/s/slurm/job")
echo "1. slurm backend: job $job1, $total points in $((SECONDS - t)) s"
t=$SECONDS
run "$work/local.log" "$grugsim" sweep "$work/spec.toml" --out "$work/l" -j 2
echo "   local backend: $((SECONDS - t)) s"
check_complete "run 1"
echo "   every point folder exactly once, $total ok rows, results.csv identical to the local backend's"

# 2. One point lost: only it is resubmitted.
victim=$(echo "$ids" | sed -n 2p)
rm -rf "${work:?}/s/points/$victim"
take_stamps
run "$work/slurm2.log" slurm_sweep
grep -q "$((total - 1)) already finished, 1 to run" "$work/slurm2.log" || { cat "$work/slurm2.log"; fail "re-run did not skip finished points"; }
[ "$(lines "$work/s/slurm/points.txt")" -eq 1 ] && [ "$(cat "$work/s/slurm/points.txt")" = "$victim" ] ||
    fail "points.txt should hold only $victim: $(cat "$work/s/slurm/points.txt")"
check_stamps "run 2"
check_complete "run 2"
echo "2. deleted $victim: only it was resubmitted (job $(cat "$work/s/slurm/job")); results.csv identical again"

# 3. Submitted with --no-wait, cancelled before it ran: a re-run resubmits the unfinished points.
gone=$(echo "$ids" | sed -n '1p;4p')
for id in $gone; do rm -rf "${work:?}/s/points/$id"; done
run "$work/slurm3a.log" slurm_sweep --no-wait --sbatch-arg=--hold
job3=$(cat "$work/s/slurm/job")
grep -q "submitted Slurm job array $job3 (2 points)" "$work/slurm3a.log" || { cat "$work/slurm3a.log"; fail "--no-wait did not print the job id"; }
scancel "$job3"
job_gone "$job3" || fail "cancelled job $job3 still queued"
take_stamps
run "$work/slurm3b.log" slurm_sweep
job3b=$(cat "$work/s/slurm/job")
[ "$job3b" != "$job3" ] || fail "re-run after scancel did not submit a new job"
[ "$(sort "$work/s/slurm/points.txt")" = "$(echo "$gone" | sort)" ] || fail "re-run after scancel submitted: $(cat "$work/s/slurm/points.txt")"
check_stamps "run 3"
check_complete "run 3"
echo "3. --no-wait job $job3 cancelled: the re-run resubmitted exactly its 2 points (job $job3b)"

# 4. A runner gone while its job is still queued: the re-run waits for that job, submits nothing.
victim=$(echo "$ids" | sed -n 3p)
rm -rf "${work:?}/s/points/$victim"
run "$work/slurm4a.log" slurm_sweep --no-wait --sbatch-arg=--hold
job4=$(cat "$work/s/slurm/job")
slurm_sweep > "$work/slurm4b.log" 2>&1 &
runner=$!
for _ in $(seq 1 100); do grep -q "still queued or running" "$work/slurm4b.log" && break; sleep 0.1; done
grep -q "Slurm job $job4 from an earlier submission is still queued or running" "$work/slurm4b.log" ||
    { cat "$work/slurm4b.log"; fail "re-run did not wait for the queued job $job4"; }
scontrol release "$job4"
rc=0; wait "$runner" || rc=$?
[ "$rc" -eq 0 ] || { cat "$work/slurm4b.log"; fail "waiting re-run exited $rc"; }
[ "$(cat "$work/s/slurm/job")" = "$job4" ] || fail "the waiting re-run submitted another job"
grep -q "submitted Slurm job array" "$work/slurm4b.log" && fail "the waiting re-run submitted again"
check_complete "run 4"
echo "4. re-run while job $job4 was held: waited for it, no second submission; results.csv identical"

# 5. More points than one array may hold (--slurm-max-array 2): successive arrays,
#    the same result.
rm -rf "${work:?}/s"
run "$work/slurm5.log" slurm_sweep --slurm-max-array 2
n=$(grep -c "submitted Slurm job array" "$work/slurm5.log" || true)
[ "$n" -eq $(( (total + 1) / 2 )) ] || { cat "$work/slurm5.log"; fail "expected $(( (total + 1) / 2 )) arrays, got $n"; }
check_complete "run 5"
echo "5. --slurm-max-array 2: $n arrays one after another; results.csv identical"

echo "slurm_sweep: $((SECONDS - t0)) s in all"
echo PASS
