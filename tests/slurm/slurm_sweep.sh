#!/usr/bin/env bash
# A sweep on a real batch engine (issue 17): brings up a single-node Slurm cluster on
# loopback (munged + slurmctld + slurmd, all in a scratch folder, nothing in /etc), submits
# the sweep as a job array of shards, kills one array task mid-run, resubmits that shard
# with --resume, merges the parts, and checks that every run is there exactly once and
# equals a local sweep (timing fields aside).
# Usage: tests/slurm/slurm_sweep.sh VMCS_BINARY
# Exit 0 pass, 1 fail, 77 skip (Slurm or munge missing, not root, or the cluster does not start;
# the reason is printed).
set -euo pipefail
vmcs="$(realpath "$1")"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
skip() { echo "SKIP: $*"; exit 77; }
for b in munged mungekey slurmctld slurmd sbatch squeue scancel sinfo; do
  command -v "$b" >/dev/null 2>&1 || [[ -x "/usr/sbin/$b" ]] || skip "$b not installed (Debian: slurm-wlm, munge)"
done
export PATH="$PATH:/usr/sbin"
[[ "$(id -u)" -eq 0 ]] || skip "needs root (slurmd runs jobs as their submitting user; munged as root needs --force)"

dir="$(mktemp -d /tmp/vmcs-slurm.XXXXXX)"
chmod 0700 "$dir"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  sleep 0.5
  for p in "${pids[@]}"; do kill -9 "$p" 2>/dev/null || true; done
  if [[ "${VMCS_KEEP_SLURM_DIR:-0}" != 1 ]]; then rm -rf "$dir"; else echo "kept $dir"; fi
}
trap cleanup EXIT
logs() { for f in "$dir"/*.log; do echo "== $f"; tail -20 "$f"; done; }

# munge: its own key, socket and logs.
mungekey --create --keyfile="$dir/munge.key" >/dev/null 2>&1 || skip "mungekey could not create a key"
chmod 0400 "$dir/munge.key"
munged --force --foreground --socket="$dir/munge.socket" --key-file="$dir/munge.key" \
  --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munged.seed" >"$dir/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 50); do [[ -S "$dir/munge.socket" ]] && break; sleep 0.1; done
[[ -S "$dir/munge.socket" ]] || { logs; skip "munged did not start"; }

# Free ports on loopback for the controller and the node daemon.
read -r ctld_port slurmd_port < <(/usr/bin/python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
host="$(hostname -s)"
mkdir -p "$dir/state" "$dir/spool" "$dir/work"
cat >"$dir/slurm.conf" <<CONF
ClusterName=vmcs-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
CONF
export SLURM_CONF="$dir/slurm.conf"
slurmctld -D -f "$SLURM_CONF" >"$dir/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" -N "$host" >"$dir/slurmd.out" 2>&1 &
pids+=($!)
up=0
for _ in $(seq 100); do
  if sinfo -h -o '%T' 2>/dev/null | grep -Eq '^(idle|mixed|allocated)'; then up=1; break; fi
  sleep 0.2
done
[[ $up -eq 1 ]] || { logs; cat "$dir"/*.out; skip "the single-node Slurm cluster did not come up"; }
echo "slurm: single node '$host' up on 127.0.0.1:$ctld_port"

# The experiment: 16 runs of about a second each, 4 shards.
cp "$here/sweep.yaml" "$dir/work/sweep.yaml"
sed -i "s#@ROOT@#$(cd "$here/../.." && pwd)#" "$dir/work/sweep.yaml"
cd "$dir/work"
shards=4
job=$(sbatch --parsable --array=0-$((shards - 1)) --output="$dir/work/task-%a.out" --chdir="$dir/work" \
  --wrap "exec '$vmcs' sweep sweep.yaml --shard \$SLURM_ARRAY_TASK_ID/$shards -q -o part-\$SLURM_ARRAY_TASK_ID.jsonl")
echo "slurm: submitted job array $job (shards 0-$((shards - 1)))"
# Kill shard 1 once it has written a row (so something must be resumed), before it finishes.
victim=1
for _ in $(seq 600); do
  [[ -s "part-$victim.jsonl" ]] && break
  sleep 0.1
done
[[ -s "part-$victim.jsonl" ]] || { logs; echo "FAIL: shard $victim never wrote a row"; exit 1; }
scancel --signal=KILL --full "${job}_$victim"
echo "slurm: killed array task ${job}_$victim after $(wc -l <"part-$victim.jsonl") rows"
wait_for() {  # jobs leave the queue
  for _ in $(seq 1200); do
    [[ -z "$(squeue -h -j "$1" 2>/dev/null)" ]] && return 0
    sleep 0.25
  done
  logs; echo "FAIL: job $1 did not finish"; exit 1
}
wait_for "$job"
rows_before=$(wc -l <"part-$victim.jsonl")
# Requeue the killed shard with --resume (a new job: the old one's command had no --resume).
again=$(sbatch --parsable --output="$dir/work/resume.out" --chdir="$dir/work" \
  --wrap "exec '$vmcs' sweep sweep.yaml --shard $victim/$shards --resume -q -o part-$victim.jsonl")
wait_for "$again"
echo "slurm: shard $victim resumed by job $again ($rows_before rows kept)"
cat part-*.jsonl >merged.jsonl
"$vmcs" sweep sweep.yaml -q -o local.jsonl
/usr/bin/python3 - merged.jsonl local.jsonl <<'PY'
import collections, json, sys
def rows(path):
    out = []
    for line in open(path):
        r = json.loads(line)
        for k in ("wall_time_s", "cpu_time_s", "real_time_factor"):
            r.pop(k, None)
        out.append(r)
    return out
merged, local = rows(sys.argv[1]), rows(sys.argv[2])
count = collections.Counter(r["run"] for r in merged)
dup = sorted(k for k, c in count.items() if c != 1)
missing = sorted(set(r["run"] for r in local) - set(count))
if dup or missing:
    sys.exit(f"FAIL: runs twice {dup}, missing {missing}")
by_run = {r["run"]: r for r in merged}
diff = [r["run"] for r in local if by_run[r["run"]] != r]
if diff:
    sys.exit(f"FAIL: runs {diff} differ from the local sweep")
print(f"PASS: {len(merged)} runs, each once, equal to the local sweep")
PY
