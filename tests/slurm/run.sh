#!/usr/bin/env bash
# A real, single-node SLURM cluster on this machine, and the workflow run on it
# through workflow/profiles/slurm (snakemake-executor-plugin-slurm).
#
#   bash tests/slurm/run.sh            # as root, from any directory
#
# 1. installs Debian's slurm-wlm and munge if they are missing (apt-get);
# 2. starts its own munged, slurmctld and slurmd with a configuration of its
#    own in a scratch directory (accounting off, so job status comes from
#    squeue; MinJobAge long enough for that). Nothing under /etc is changed:
#    the commands here read $SLURM_CONF, and slurmd runs "configless" (it
#    fetches the configuration from slurmctld and links it at /run/slurm/conf),
#    because the executor's job step drops SLURM_* variables before its srun;
# 3. builds a small synthetic cohort (tests/slurm/config.yaml) twice, locally
#    and through the SLURM profile, each in its own scratch directory;
# 4. checks that the jobs went through sbatch (the executor's job ids against
#    slurmctld's log and squeue), and that both builds wrote the same Parquet
#    files with identical contents;
# 5. stops the daemons it started (trap on exit) and exits non-zero on any failure.
#
# Environment: HJ_SLURM_KEEP=1 keeps the scratch directory; HJ_SLURM_PORT
# (default 16817) is slurmctld's port, slurmd uses the next one;
# HJ_SLURM_TIMEOUT (default 900) bounds each build in seconds;
# HJ_SLURM_SUMMARY=FILE writes the measured figures there as key=value.
set -euo pipefail

HERE="$(cd "$(dirname "$0")" && pwd)"
REPO="$(cd "$HERE/../.." && pwd)"
PROFILE="$REPO/workflow/profiles/slurm"
PORT="${HJ_SLURM_PORT:-16817}"
t0=$(date +%s)
say() { printf '[slurm-test %4ss] %s\n' "$(( $(date +%s) - t0 ))" "$*"; }
fail() { say "FAIL: $*"; exit 1; }

[ "$(id -u)" -eq 0 ] || fail "run as root (it installs packages and starts daemons)"
command -v snakemake >/dev/null || fail "snakemake not on PATH: activate the venv made by 'pip install -r environment.txt'"
python -c "import snakemake_executor_plugin_slurm" 2>/dev/null \
    || fail "snakemake-executor-plugin-slurm is not installed: pip install -r environment.txt"

# ---- 1. packages ------------------------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    say "installing slurm-wlm and munge (apt-get)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi
say "$(slurmctld -V), $(munged --version | cut -d' ' -f1)"

# ---- 2. the cluster ---------------------------------------------------------
SCRATCH="$(mktemp -d /tmp/hj-slurm.XXXXXX)"
C="$SCRATCH/cluster"
mkdir -p "$C/munge" "$C/ctld" "$C/spool" "$C/log"
chmod 755 "$C/munge"
PIDS=()
BUILD_PID=""
MADE_DIRS=()
for d in /run/munge /run/slurm; do [ -d "$d" ] || MADE_DIRS+=("$d"); done

cleanup() {
    rc=$?
    set +e
    if [ -n "$BUILD_PID" ]; then      # a build still running: stop it first (it cancels its jobs)
        kill "$BUILD_PID" 2>/dev/null
        for _ in $(seq 100); do kill -0 "$BUILD_PID" 2>/dev/null || break; sleep 0.1; done
        kill -9 "$BUILD_PID" 2>/dev/null
    fi
    for pid in "${PIDS[@]}"; do
        kill "$pid" 2>/dev/null
    done
    for pid in "${PIDS[@]}"; do
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        kill -9 "$pid" 2>/dev/null
    done
    if [ "$rc" -ne 0 ]; then
        for f in "$C"/log/*.log; do
            [ -f "$f" ] && { echo "--- tail of $f"; tail -n 30 "$f"; }
        done
    fi
    # the link slurmd made for clients on this node, if it points into our scratch
    if [ -L /run/slurm/conf ] && [[ "$(readlink /run/slurm/conf)" == "$C"/* ]]; then
        rm -f /run/slurm/conf
    fi
    for d in "${MADE_DIRS[@]}"; do rmdir "$d" 2>/dev/null; done   # ours, if left empty
    if [ "${HJ_SLURM_KEEP:-0}" = 1 ]; then
        say "scratch kept: $SCRATCH"
    else
        rm -rf "$SCRATCH"
    fi
    say "daemons stopped; exit $rc"
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# munge: slurmd fetches its configuration through the default munge socket
# (slurmd 22.05 has no option for another one), so munged listens there. An
# munged already answering there is used as it is; else one is started with
# a key of its own (the machine's /etc/munge is not touched) and stopped at exit.
MUNGE_SOCKET=/run/munge/munge.socket.2
if [ -S "$MUNGE_SOCKET" ] && munge -n -S "$MUNGE_SOCKET" 2>/dev/null | unmunge -S "$MUNGE_SOCKET" >/dev/null 2>&1; then
    say "using the munged already running on $MUNGE_SOCKET"
else
    mkdir -p /run/munge
    chmod 755 /run/munge
    dd if=/dev/urandom of="$C/munge/munge.key" bs=1024 count=1 status=none
    chmod 400 "$C/munge/munge.key"
    munged --foreground --force --socket="$MUNGE_SOCKET" --key-file="$C/munge/munge.key" \
        --pid-file="$C/munge/munged.pid" --seed-file="$C/munge/munged.seed" \
        --log-file="$C/log/munged.log" >"$C/log/munged.out" 2>&1 &
    PIDS+=($!)
    for _ in $(seq 50); do munge -n -S "$MUNGE_SOCKET" >/dev/null 2>&1 && break; sleep 0.1; done
    munge -n -S "$MUNGE_SOCKET" >/dev/null 2>&1 || fail "munged did not start (see $C/log/munged.out)"
fi

[ ! -e /etc/slurm/slurm.conf ] || fail "/etc/slurm/slurm.conf exists: this machine has a SLURM set-up of its own, not touched here"
[ ! -e /run/slurm/conf ] || fail "/run/slurm/conf exists (another configless slurmd on this machine?)"
NODE="$(hostname -s)"
CPUS=$(nproc)
MEM_MB=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 3 / 4 ))
# The partition is the one the profile names, so that the profile runs as it is.
PARTITION=$(python - "$PROFILE/profile.yaml" <<'EOF'
import sys, yaml
print(yaml.safe_load(open(sys.argv[1]))["default-resources"]["slurm_partition"])
EOF
)
export SLURM_CONF="$C/slurm.conf"
cat > "$SLURM_CONF" <<EOF
# single-node test cluster written by tests/slurm/run.sh
ClusterName=humanjoint-test
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$(( PORT + 1 ))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$C/ctld
SlurmdSpoolDir=$C/spool
SlurmctldPidFile=$C/slurmctld.pid
SlurmdPidFile=$C/slurmd.pid
SlurmctldLogFile=$C/log/slurmctld.log
SlurmdLogFile=$C/log/slurmd.log
SlurmctldParameters=enable_configless
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
# no accounting: sacct has nothing to read, the executor asks squeue, which
# shows a finished job for MinJobAge seconds (the plugin needs >= 3 x its
# first status-check delay)
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=600
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=$PARTITION Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -D -i -f "$SLURM_CONF" >"$C/log/slurmctld.out" 2>&1 &
PIDS+=($!)
for _ in $(seq 30); do scontrol ping >/dev/null 2>&1 && break; sleep 1; done
slurmd -D --conf-server "127.0.0.1:$PORT" >"$C/log/slurmd.out" 2>&1 &
PIDS+=($!)

for _ in $(seq 60); do
    state=$(sinfo -h -N -o '%T' 2>/dev/null | head -n1 || true)
    [ "$state" = idle ] && break
    sleep 1
done
[ "$state" = idle ] || fail "the node did not come up (state: '${state:-none}')"
say "cluster up: node $NODE ($CPUS CPUs, $MEM_MB MB), partition $PARTITION, port $PORT"
if [ "${HJ_SLURM_HOLD:-0}" = 1 ]; then   # debugging: keep the cluster up until told
    say "holding: export SLURM_CONF=$SLURM_CONF; touch $SCRATCH/release to go on"
    while [ ! -e "$SCRATCH/release" ]; do sleep 2; done
fi

# ---- 3. the same small cohort, locally and through the profile --------------
for build in local slurm; do
    mkdir -p "$SCRATCH/$build/config"
    cp "$HERE/config.yaml" "$SCRATCH/$build/config/config.yaml"
done
SMK=(snakemake -s "$REPO/Snakefile")

say "local build (--cores 2)"
# build NAME ARGS...: snakemake in $SCRATCH/NAME, output in $SCRATCH/NAME.log,
# wall time in seconds in $BUILD_SECONDS; run in the background so that the
# exit trap can stop it
build() {
    local name=$1; shift
    local start; start=$(date +%s.%N)
    (cd "$SCRATCH/$name" && exec timeout "${HJ_SLURM_TIMEOUT:-900}" "${SMK[@]}" -d "$SCRATCH/$name" "$@") \
        >"$SCRATCH/$name.log" 2>&1 &
    BUILD_PID=$!
    local rc=0
    wait "$BUILD_PID" || rc=$?
    BUILD_PID=""
    BUILD_SECONDS=$(python -c "print(f'{$(date +%s.%N) - $start:.1f}')")
    if [ "$rc" -ne 0 ]; then
        tail -n 60 "$SCRATCH/$name.log"
        fail "$name build failed (exit $rc after $BUILD_SECONDS s)"
    fi
}

build local --cores 2
local_s=$BUILD_SECONDS

# Test-cluster settings on the command line, site settings from the profile:
# no account and status via squeue (no accounting here), the first status
# check after 5 s instead of 40 s (the jobs here take seconds), the
# executor's SLURM logs kept.
say "SLURM build through $PROFILE"
build slurm --workflow-profile "$PROFILE" \
    --slurm-no-account --slurm-status-command squeue --slurm-init-seconds-before-status-checks 5 \
    --slurm-keep-successful-logs
slurm_s=$BUILD_SECONDS

# ---- 4. checks --------------------------------------------------------------
mapfile -t ids < <(grep -oE 'submitted with SLURM jobid [0-9]+' "$SCRATCH/slurm.log" | awk '{print $NF}' | sort -n)
[ "${#ids[@]}" -ge 1 ] || fail "the executor reports no sbatch submission (see $SCRATCH/slurm.log)"
for id in "${ids[@]}"; do
    grep -qE "_slurm_rpc_submit_batch_job: JobId=$id " "$C/log/slurmctld.log" \
        || fail "job $id is not in slurmctld's log of batch submissions"
    st=$(squeue -h -j "$id" --states=all -o '%T' 2>/dev/null || true)
    [ "$st" = COMPLETED ] || fail "SLURM job $id is '${st:-gone}', not COMPLETED"
done
n_ctld=$(grep -c "_slurm_rpc_submit_batch_job" "$C/log/slurmctld.log" || true)
[ "$n_ctld" -eq "${#ids[@]}" ] || fail "slurmctld saw $n_ctld submissions, the executor reports ${#ids[@]}"
# one benchmark TSV per job; benchmark_summary is a local rule, never submitted
n_rules=$(find "$SCRATCH/local/results/benchmarks" -name '*.tsv' -not -path '*/summary/*' | wc -l)
say "sbatch submissions: ${#ids[@]} SLURM jobs (ids ${ids[0]}..${ids[-1]}), all COMPLETED, for $n_rules workflow jobs"

python "$HERE/compare.py" "$SCRATCH/local/results" "$SCRATCH/slurm/results" \
    || fail "the SLURM build differs from the local build"

say "wall time: local ${local_s} s, SLURM ${slurm_s} s"
printf 'slurm_jobs=%s workflow_jobs=%s local_s=%s slurm_s=%s\n' "${#ids[@]}" "$n_rules" "$local_s" "$slurm_s" \
    > "${HJ_SLURM_SUMMARY:-/dev/null}"
say "PASS"
