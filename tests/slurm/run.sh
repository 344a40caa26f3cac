#!/usr/bin/env bash
# A real scheduler hands out the shards: a one-node Slurm cluster on this machine (munged, slurmctld and
# slurmd started here as root with a generated slurm.conf, on ports of their own) runs
# `sbatch --wait --array=0-3` of `gltf-retime resample DIR -o OUT --shard auto`, and the outputs must equal
# one run's. Exits 77 (skipped), saying why, where the daemons are missing or cannot start.
# Usage: run.sh TOOL SAMPLES_DIR WORK_DIR
set -uo pipefail
tool=$1 samples=$2 work=$3
skip() { echo "skipped: $*"; exit 77; }
for cmd in munged slurmctld slurmd sbatch sinfo; do
  command -v "$cmd" >/dev/null || [[ -x /usr/sbin/$cmd ]] || skip "$cmd is not installed (Debian: slurmctld slurmd slurm-client munge)"
done
[[ $(id -u) == 0 ]] || skip "the daemons are started as root"
export PATH=$PATH:/usr/sbin
rm -rf "$work" && mkdir -p "$work"/{munge,spool,state,log,in,out,whole} && chmod 700 "$work/munge"
work=$(cd "$work" && pwd)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  sleep 0.5
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null; done
}
trap cleanup EXIT

# munge with a key and socket of its own, so that a system munged (if any) is left alone.
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none && chmod 400 "$work/munge/munge.key"
munged --force --socket="$work/munge/munge.socket" --key-file="$work/munge/munge.key" --pid-file="$work/munge/munged.pid" \
  --log-file="$work/munge/munged.log" --seed-file="$work/munge/munged.seed" || skip "munged did not start: $(tail -n 3 "$work/munge/munged.log" 2>/dev/null)"
pids+=("$(cat "$work/munge/munged.pid" 2>/dev/null)")

node=$(hostname -s)
base=$(( 20000 + RANDOM % 20000 ))
cat >"$work/slurm.conf" <<CONF
ClusterName=retimetest
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$base
SlurmdPort=$((base + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool/%n
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
ReturnToService=2
SchedulerType=sched/builtin
NodeName=$node NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=retime Nodes=$node Default=YES MaxTime=INFINITE State=UP OverSubscribe=FORCE:4
CONF
export SLURM_CONF=$work/slurm.conf
slurmctld -i -f "$SLURM_CONF" || skip "slurmctld did not start: $(tail -n 3 "$work/log/slurmctld.log" 2>/dev/null)"
sleep 1
pids+=("$(cat "$work/slurmctld.pid" 2>/dev/null)")
mkdir -p "$work/spool/$node"
slurmd -f "$SLURM_CONF" -N "$node" || skip "slurmd did not start: $(tail -n 3 "$work/log/slurmd.log" 2>/dev/null)"
sleep 1
pids+=("$(cat "$work/slurmd.pid" 2>/dev/null)")
up=0
for _ in $(seq 60); do
  if sinfo -h -N -o '%t' 2>/dev/null | grep -Eq '^(idle|mix|alloc)'; then up=1; break; fi
  sleep 0.5
done
((up)) || skip "the Slurm node did not come up: $(sinfo -h -N 2>&1 | head -n 2); $(tail -n 3 "$work/log/slurmd.log" 2>/dev/null)"

# The inputs: the samples in two folders; one plain run to compare with.
mkdir -p "$work/in/sub"
cp "$samples"/arm.gltf "$samples"/arm.bin "$samples"/arm_albedo.png "$work/in/sub/"
cp "$samples"/multi_clip.glb "$samples"/draco_arm.glb "$samples"/strided.glb "$samples"/pointer.gltf "$samples"/pointer.bin "$work/in/"
"$tool" resample "$work/in" -o "$work/whole" --fps 30 -q || { echo "FAIL: the plain run failed"; exit 1; }

timeout 300 sbatch --wait --array=0-3 --output="$work/log/task-%a.out" --error="$work/log/task-%a.err" \
  --wrap "'$tool' resample '$work/in' -o '$work/out' --fps 30 -q --shard auto --report \"$work/log/report-\$SLURM_ARRAY_TASK_ID.json\"" \
  || { echo "FAIL: sbatch --wait reported a failed task"; tail -n 5 "$work"/log/task-*.err "$work/log/slurmctld.log"; exit 1; }
failed=0
for t in 0 1 2 3; do
  grep -q "\"shard\": \"$t/4\"" "$work/log/report-$t.json" || { echo "FAIL: task $t did not take shard $t/4"; cat "$work/log/report-$t.json"; failed=1; }
done
listing() { (cd "$1" && find . -type f -print0 | sort -z | xargs -0 sha256sum); }
if ! diff <(listing "$work/whole") <(listing "$work/out"); then echo "FAIL: the shards' outputs differ from one run's"; failed=1; fi
if ((failed)); then echo "0 passed, 1 failed"; exit 1; fi
echo "slurm: 4 array tasks took shards 0/4..3/4; their outputs equal one run's ($(listing "$work/out" | wc -l) files)"
echo "1 passed, 0 failed"
