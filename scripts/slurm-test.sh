#!/usr/bin/env bash
# A real Slurm run of an experiment, checked against a local run of the same experiment.
#
# Installs Debian's slurm-wlm and munge, starts a one-node cluster on this machine
# (munged, slurmctld and slurmd on localhost, with a minimal slurm.conf written here,
# its state in a temporary folder), submits experiments/slurm/table1.sbatch as a job
# array over the shards of the experiment with the merge as a dependent job, waits for
# both, and compares the merged table with `capbench run` of the same experiment on
# this machine: the two CSV tables must be identical. Every daemon it started is
# stopped at the end, whatever happened.
#
#   bash scripts/slurm-test.sh [CAPBENCH_BIN] [EXPERIMENT] [SHARDS]
#
# Defaults: build/ci/experiments/capbench (the test command's ci stage), the smoke
# experiment, 3 shards. Must run as root (slurmd and munged need it). Exit 0 when the
# tables agree, 1 when they do not or a job failed.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
bin=$(realpath "${1:-build/ci/experiments/capbench}")
experiment=$(realpath "${2:-experiments/smoke.yaml}")
shards=${3:-3}
[ -x "$bin" ] || { echo "slurm-test: no capbench binary at $bin" >&2; exit 2; }
[ "$(id -u)" -eq 0 ] || { echo "slurm-test: must run as root (slurmd, munged)" >&2; exit 2; }

export DEBIAN_FRONTEND=noninteractive
need=()
for p in slurm-wlm munge; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${need[@]}"
fi

work=$(mktemp -d /tmp/capbench-slurm.XXXXXX)
chmod 755 "$work"  # the munge user reaches its folder below
pids=()
cleanup() {
  local rc=$?
  if [ -n "${SLURM_CONF:-}" ] && [ -f "$SLURM_CONF" ]; then scancel --user=root >/dev/null 2>&1 || true; fi
  for f in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munged.pid"; do
    if [ -f "$f" ]; then kill "$(cat "$f")" 2>/dev/null || true; fi
  done
  # Wait for the daemons to go, so that none outlives the script.
  for _ in $(seq 1 50); do
    alive=0
    for f in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munged.pid"; do
      if [ -f "$f" ] && kill -0 "$(cat "$f")" 2>/dev/null; then alive=1; fi
    done
    [ $alive -eq 0 ] && break
    sleep 0.2
  done
  for f in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munged.pid"; do
    if [ -f "$f" ]; then kill -9 "$(cat "$f")" 2>/dev/null || true; fi
  done
  if [ $rc -ne 0 ]; then
    echo "slurm-test: failed; logs:" >&2
    tail -n 20 "$work"/*.log "$work"/logs/* 2>/dev/null >&2 || true
  fi
  rm -rf "$work"
  exit $rc
}
trap cleanup EXIT

# munge: its own key (a private folder) and socket (a folder everyone may enter, as
# munged requires) under the work folder, run as the munge user.
mkdir -p "$work/munge-key" "$work/munge"
dd if=/dev/urandom of="$work/munge-key/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$work/munge-key" "$work/munge"
chmod 700 "$work/munge-key"
chmod 400 "$work/munge-key/munge.key"
chmod 755 "$work/munge"
socket="$work/munge/munge.socket"
runuser -u munge -- /usr/sbin/munged --key-file="$work/munge-key/munge.key" --socket="$socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" --seed-file="$work/munge/seed"
for _ in $(seq 1 50); do [ -f "$work/munge/munged.pid" ] && break; sleep 0.1; done
cp "$work/munge/munged.pid" "$work/munged.pid"

# A one-node cluster: this machine under its short host name, every CPU and most of
# its memory, no cgroups (a container may have none to give), ports off the defaults.
host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print int($2 / 1024)}' /proc/meminfo) * 3 / 4 ))
mkdir -p "$work/state" "$work/spool" "$work/logs"
cat > "$work/slurm.conf" <<EOF
ClusterName=capbench
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
MinJobAge=300
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=capbench Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$work/slurm.conf"
slurmctld -i
slurmd
for _ in $(seq 1 100); do
  sinfo -h -o '%T' 2>/dev/null | grep -qE '^(idle|mixed|allocated)' && break
  sleep 0.2
done
sinfo -h -o '%N %T %c' | sed 's/^/slurm-test: node /'

# The job array and the dependent merge, as a user would submit them.
t0=$(date +%s)
runs="$work/runs"
array=$(sbatch --parsable --array=0-$((shards - 1)) --cpus-per-task=1 --mem=1G \
  --output="$work/logs/shard-%a.out" --chdir="$root" \
  --export=ALL,CAPBENCH_BIN="$bin",EXPERIMENT="$experiment",OUT_ROOT="$runs" \
  experiments/slurm/table1.sbatch)
merge=$(sbatch --parsable --dependency=afterok:"$array" --kill-on-invalid-dep=yes --mem=1G \
  --output="$work/logs/merge.out" --chdir="$root" \
  --wrap "'$bin' merge $runs/shard-* --out $runs/all && '$bin' table $runs/all --format csv > $runs/all/table.csv")
echo "slurm-test: submitted array $array ($shards shards of $(basename "$experiment")), merge $merge"

# Wait for both: a job leaves squeue when it ends; sacct is not configured, so the
# outcome is read from scontrol while the job is still remembered (MinJobAge).
state() { scontrol show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | sort -u | cut -d= -f2 | tr '\n' ' '; }
deadline=$(( $(date +%s) + ${CAPBENCH_SLURM_TIMEOUT:-900} ))
while :; do
  s=$(state "$merge")
  case "$s" in
    *COMPLETED*) break ;;
    *FAILED*|*CANCELLED*|*TIMEOUT*|*NODE_FAIL*|*OUT_OF_MEMORY*)
      echo "slurm-test: merge job $merge ended $s (array: $(state "$array"))" >&2; exit 1 ;;
  esac
  if [ "$(date +%s)" -gt "$deadline" ]; then echo "slurm-test: timed out (array: $(state "$array"), merge: $s)" >&2; exit 1; fi
  sleep 1
done
echo "slurm-test: array $(state "$array")and merge COMPLETED in $(( $(date +%s) - t0 )) s"

# The same experiment in one local run, and the two tables side by side.
"$bin" run "$experiment" --out "$work/local" --no-table --quiet
"$bin" table "$work/local" --format csv > "$work/local.csv"
if ! cmp -s "$runs/all/table.csv" "$work/local.csv"; then
  echo "slurm-test: the merged Slurm table differs from the local run's:" >&2
  diff "$runs/all/table.csv" "$work/local.csv" >&2 || true
  exit 1
fi
echo "slurm-test: the merged table of $shards Slurm shards equals the local run's ($(($(wc -l < "$work/local.csv") - 1)) cells)"
