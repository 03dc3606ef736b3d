#!/usr/bin/env bash
# The smoke sweep on a single-node Slurm (scripts/slurm/README.md): installs slurm-wlm and munge
# with apt-get when missing (root only), starts munged (unless one answers), slurmctld and slurmd
# with a private slurm.conf on private ports, submits the sweep with scripts/slurm/submit_sweep.sh
# as a 4-task job array + dependent merge, checks that the merged summary.csv equals a local
# batch's byte for byte, and stops the daemons it started by their PIDs.
# Prints "SKIPPED: <reason>" and exits 77 when Slurm cannot be installed or started.
# Usage: test_slurm.sh WORK_DIR SWEEP.yaml SUBMIT_SCRIPT CMD...   (CMD: prefix of batch/merge)
set -uo pipefail
WORK="$1"; SWEEP="$2"; SUBMIT="$3"; shift 3
CMD=("$@")
SKIP=77
rm -rf "$WORK" && mkdir -p "$WORK"
skip() { echo "SKIPPED: $*"; exit $SKIP; }
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
pass() { echo "ok: $*"; }
export PATH="$PATH:/usr/sbin:/sbin"

# ---- 1. slurm-wlm and munge ----
have_slurm() {
  local b
  for b in sbatch squeue sinfo scontrol slurmctld slurmd munged munge unmunge; do
    command -v "$b" >/dev/null || return 1
  done
}
if ! have_slurm; then
  [[ $(id -u) -eq 0 ]] || skip "slurm-wlm/munge are not installed and installing needs root"
  command -v apt-get >/dev/null || skip "slurm-wlm/munge are not installed and there is no apt-get"
  echo "installing slurm-wlm and munge with apt-get (log: $WORK/apt.log)"
  export DEBIAN_FRONTEND=noninteractive
  if ! apt-get install -y --no-install-recommends slurm-wlm munge >"$WORK/apt.log" 2>&1; then
    apt-get update >>"$WORK/apt.log" 2>&1 &&
      apt-get install -y --no-install-recommends slurm-wlm munge >>"$WORK/apt.log" 2>&1 ||
      skip "apt-get install slurm-wlm munge failed: $(tail -1 "$WORK/apt.log")"
  fi
  have_slurm || skip "slurm-wlm/munge installed but their commands are missing"
fi
[[ $(id -u) -eq 0 ]] || skip "slurmd must run as root for this single-node set-up"

PIDS=()
cleanup() {
  local p
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${PIDS[@]}"; do
    for _ in $(seq 1 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$p" 2>/dev/null
  done
}
trap cleanup EXIT

# ---- 2. munge: reuse a running munged, else start one as the munge user ----
if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  echo "munged already running: reusing it"
else
  [[ -r /etc/munge/munge.key ]] || skip "no /etc/munge/munge.key"
  mkdir -p /run/munge /var/log/munge /var/lib/munge
  chown munge:munge /run/munge /var/log/munge /var/lib/munge
  chmod 0755 /run/munge
  setpriv --reuid=munge --regid=munge --init-groups /usr/sbin/munged -F >"$WORK/munged.out" 2>&1 &
  PIDS+=($!)
  for _ in $(seq 1 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
  munge -n 2>/dev/null | unmunge >/dev/null 2>&1 || skip "munged did not start: $(tail -2 "$WORK/munged.out")"
fi

# ---- 3. slurmctld + slurmd on private ports with a private configuration ----
S="$WORK/slurm"
mkdir -p "$S/state" "$S/spool" "$S/log"
port=$((17000 + ($$ % 1000) * 2))
cat >"$S/slurm.conf" <<CONF
ClusterName=ibvstest
SlurmctldHost=localhost
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MinJobAge=600
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
StateSaveLocation=$S/state
SlurmdSpoolDir=$S/spool
SlurmctldPidFile=$S/slurmctld.pid
SlurmdPidFile=$S/slurmd.pid
SlurmctldLogFile=$S/log/slurmctld.log
SlurmdLogFile=$S/log/slurmd.log
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$S/slurm.conf"
t0=$(date +%s)
slurmctld -D -f "$SLURM_CONF" >"$S/log/slurmctld.out" 2>&1 &
PIDS+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" >"$S/log/slurmd.out" 2>&1 &
PIDS+=($!)
state=""
for _ in $(seq 1 300); do
  state=$(sinfo -h -n localhost -o %T 2>/dev/null | head -1)
  [[ "$state" == idle ]] && break
  sleep 0.2
done
[[ "$state" == idle ]] || skip "Slurm did not start (node state '$state'; logs in $S/log): $(tail -2 "$S/log/slurmctld.log" 2>/dev/null)"
echo "Slurm up in $(($(date +%s) - t0)) s (slurmctld pid ${PIDS[-2]}, slurmd pid ${PIDS[-1]}, port $port)"

# ---- 4. Local reference batch, then the job array + merge ----
"${CMD[@]}" batch "$SWEEP" --out "$WORK/local" --jobs 2 >/dev/null 2>"$WORK/local.err" ||
  fail "local batch: $(tail -3 "$WORK/local.err")"
OUT="$WORK/cluster"
t1=$(date +%s)
ids=$(IBVS="${CMD[*]}" bash "$SUBMIT" "$SWEEP" "$OUT" 4 2>"$WORK/submit.err") ||
  { fail "submit: $(cat "$WORK/submit.err")"; exit 1; }
read -r array merge <<<"$ids"
pass "submitted array job $array and merge job $merge"
for _ in $(seq 1 1800); do
  [[ -z $(squeue -h -t pending,running,completing,configuring -j "$array,$merge" 2>/dev/null) ]] && break
  sleep 0.5
done
echo "array + merge finished in $(($(date +%s) - t1)) s"
for k in 0 1 2 3; do
  n=$(($(wc -l <"$OUT/shard_$k/summary.csv" 2>/dev/null || echo 1) - 1))
  [[ $n -eq 2 ]] && pass "shard $k: 2 runs" || fail "shard $k: $n runs (log: $(tail -2 "$OUT/slurm/shard_$k.log" 2>/dev/null))"
done
mstate=$(scontrol show job "$merge" 2>/dev/null | grep -o 'JobState=[A-Z]*' | head -1)
[[ "$mstate" == JobState=COMPLETED ]] && pass "merge job completed" || fail "merge job: $mstate ($(cat "$OUT/slurm/merge.log" 2>/dev/null))"
grep -q "8 of 8 runs from 4 folders" "$OUT/slurm/merge.log" 2>/dev/null && pass "merge log" || fail "merge log"
cmp -s "$OUT/summary.csv" "$WORK/local/summary.csv" && pass "Slurm summary.csv identical to the local batch's" ||
  { fail "summary differs"; diff "$OUT/summary.csv" "$WORK/local/summary.csv"; }

if [[ $failures -gt 0 ]]; then echo "$failures check(s) failed"; exit 1; fi
echo "all Slurm checks passed"
