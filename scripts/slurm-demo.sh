#!/usr/bin/env bash
# A real Slurm run of the recipe in docs/scale-out.md, on a one-node cluster on this
# machine: munged, slurmctld and slurmd on localhost (Debian's slurm-wlm and munge,
# installed when missing; needs root), a job array of shards, `testbench merge`, and a
# byte-for-byte comparison with one single-process run of the same scenario.
#
#   scripts/slurm-demo.sh [SCENARIO] [SHARDS]      (default: scenarios/stiffness_sweep.ron 4)
#
# Exit 0 when the merged cases.csv and junit.xml equal the single run's byte for byte
# and summary.json differs only in command_line and threads.
set -euo pipefail
cd "$(dirname "$0")/.."
scenario=${1:-scenarios/stiffness_sweep.ron}
shards=${2:-4}
work=$(mktemp -d /tmp/slurm-demo.XXXXXX)
echo "slurm-demo: scratch folder $work"

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    apt-get install -y -qq slurm-wlm munge >/dev/null 2>&1 ||
        { apt-get update -qq >/dev/null && apt-get install -y -qq slurm-wlm munge >/dev/null; }
fi
cargo build --release --quiet
bin=$(cargo metadata --format-version 1 --no-deps |
    python3 -c 'import json,sys; print(json.load(sys.stdin)["target_directory"])')/release/testbench

# munge: a key of our own and a daemon on its own socket
mkdir -p "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 600 "$work/munge/munge.key"
socket="$work/munge/munge.socket"
munged --force --key-file="$work/munge/munge.key" --socket="$socket" \
    --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" \
    --seed-file="$work/munge/munge.seed"

node=$(hostname -s)
cpus=$(nproc)
mkdir -p "$work/state" "$work/spool"
export SLURM_CONF="$work/slurm.conf"
cat > "$SLURM_CONF" <<CONF
ClusterName=demo
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=demo Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF

stop() {
    for pidfile in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munge/munged.pid"; do
        [ -f "$pidfile" ] || continue
        pid=$(cat "$pidfile")
        kill "$pid" 2>/dev/null || continue
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
    done
}
trap stop EXIT
slurmctld -i
slurmd
for _ in $(seq 60); do
    sinfo -h -o '%t' 2>/dev/null | grep -qx idle && break
    sleep 1
done
sinfo

# the job array of docs/scale-out.md: one shard per task, one core each
cat > "$work/sweep.sbatch" <<JOB
#!/bin/bash
#SBATCH --job-name=sweep
#SBATCH --array=0-$((shards - 1))
#SBATCH --cpus-per-task=1
#SBATCH --output=$work/shard-%a.log
set -euo pipefail
code=0
"$bin" run "$PWD/$scenario" --shard "\${SLURM_ARRAY_TASK_ID}/$shards" --threads "\${SLURM_CPUS_PER_TASK}" \\
    --record None --quiet --out "$work/results/shard-\${SLURM_ARRAY_TASK_ID}" || code=\$?
[ "\$code" -le 1 ]
JOB
start=$(date +%s)
jid=$(sbatch --parsable "$work/sweep.sbatch")
echo "submitted array job $jid ($shards tasks)"
sbatch --parsable --wait --dependency=afterany:"$jid" --output="$work/merge.log" \
    --wrap "'$bin' merge $work/results/shard-* --out $work/results/merged; echo merge exit \$?" >/dev/null
echo "array and merge done in $(( $(date +%s) - start )) s"
queued=$(squeue -h -j "$jid" 2>/dev/null || true)
[ -z "$queued" ] || { echo "array still queued: $queued"; exit 1; }
for k in $(seq 0 $((shards - 1))); do
    echo "shard $k: $(head -1 "$work/results/shard-$k/"*/cases.csv >/dev/null && tail -n +2 "$work/results/shard-$k/"*/cases.csv | wc -l) cases"
done
grep -E "^merged|^merge exit|cases, .* passed" "$work/merge.log"

# the same scenario in one process
code=0
"$bin" run "$PWD/$scenario" --record None --quiet --out "$work/single" || code=$?
[ "$code" -le 1 ] || exit "$code"
name=$(basename "$(ls -d "$work"/single/*)")
merged="$work/results/merged/$name"
single="$work/single/$name"
cmp "$merged/cases.csv" "$single/cases.csv"
cmp "$merged/junit.xml" "$single/junit.xml"
python3 - "$merged/summary.json" "$single/summary.json" <<'PY'
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
for d in (a, b):
    for key in ("command_line", "threads"):
        d.pop(key)
assert a == b, "summary.json differs beyond command_line and threads"
PY
echo "slurm-demo: $shards shards merged: cases.csv and junit.xml byte-identical to one process, summary.json equal but for command_line and threads"

# scancel of a running shard: Slurm sends it SIGTERM, which the run takes as a Ctrl-C: it
# keeps the cases it finished, and merge names it as interrupted
quick="tests/scenarios/quick.ron"
cat > "$work/cancel.sbatch" <<JOB
#!/bin/bash
#SBATCH --job-name=cancel
#SBATCH --array=0-1
#SBATCH --cpus-per-task=1
#SBATCH --output=$work/cancel-%a.log
exec "$bin" run "$PWD/$quick" --cases 1024 --shard "\${SLURM_ARRAY_TASK_ID}/2" --threads 1 \
    --record None --no-verify-step --traces --out "$work/cancel/shard-\${SLURM_ARRAY_TASK_ID}"
JOB
cid=$(sbatch --parsable "$work/cancel.sbatch")
# once its first case is done (its trace is in the folder being built), cancel it
first="$work/cancel/shard-0/.quick.testbench-staging/traces/case_0000.csv"
for _ in $(seq 600); do
    [ -f "$first" ] && break
    sleep 0.1
done
[ -f "$first" ] || { echo "shard 0 finished no case"; exit 1; }
scancel "${cid}_0"
sbatch --parsable --wait --dependency=afterany:"$cid" --output="$work/cancel-merge.log" \
    --wrap "'$bin' merge $work/cancel/shard-0 $work/cancel/shard-1 --out $work/cancel/merged --quiet; echo merge exit \$?" >/dev/null
cat "$work/cancel-merge.log"
python3 - "$work/cancel/shard-0/quick/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
assert s["interrupted"] is True, s["interrupted"]
assert 1 <= s["cases"] < 512, s["cases"]
print(f"cancelled shard 0/2: {s['cases']} of its 512 cases kept, interrupted: true")
PY
grep -q "shard 0/2 ($work/cancel/shard-0) was interrupted" "$work/cancel-merge.log"
grep -q "merge exit 130" "$work/cancel-merge.log"
echo "slurm-demo: scancel kept the cancelled shard's finished cases, and merge named it (exit 130)"
