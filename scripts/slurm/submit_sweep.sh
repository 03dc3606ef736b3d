#!/usr/bin/env bash
# Submit a sweep as a Slurm job array of N shards plus a dependent merge job.
#
#   scripts/slurm/submit_sweep.sh SWEEP.yaml OUT N [extra sbatch options...]
#
# Task k of the array runs  IBVS batch SWEEP --out OUT/shard_k --shard k/N --jobs 1,
# then a job depending on the array (afterany: it also runs when a shard failed, and reports
# the missing or failed runs) runs  IBVS merge OUT/shard_0 ... OUT/shard_{N-1} --out OUT.
# Prints "ARRAY_JOB_ID MERGE_JOB_ID" on stdout. Logs: OUT/slurm/shard_<k>.log, OUT/slurm/merge.log.
# Environment: IBVS — the command in front of `batch`/`merge` (default: <repo>/build/ibvs; it
# is word-split, e.g. IBVS="build-x/ibvs_batch_driver --ibvs build-x/ibvs"); SBATCH_OPTS —
# options for both jobs (e.g. "--partition=cpu --time=02:00:00").
# The paths must be visible on the compute nodes (a shared file system).
set -euo pipefail
if [[ $# -lt 3 ]]; then
  echo "usage: $0 SWEEP.yaml OUT N [sbatch options...]" >&2
  exit 2
fi
SWEEP=$(realpath "$1"); OUT=$(realpath -m "$2"); N="$3"; shift 3
if ! [[ "$N" =~ ^[1-9][0-9]*$ ]]; then echo "$0: N must be a positive integer, got '$N'" >&2; exit 2; fi
[[ -f "$SWEEP" ]] || { echo "$0: cannot read the sweep file '$SWEEP'" >&2; exit 2; }
REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
read -r -a IBVS_CMD <<<"${IBVS:-$REPO/build/ibvs}"
IBVS_CMD[0]=$(realpath "${IBVS_CMD[0]}")
[[ -x "${IBVS_CMD[0]}" ]] || { echo "$0: '${IBVS_CMD[0]}' is not executable (build it, or set IBVS)" >&2; exit 2; }
read -r -a EXTRA <<<"${SBATCH_OPTS:-}"
EXTRA+=("$@")
mkdir -p "$OUT/slurm"

# The job scripts, with every path quoted in.
cmd=$(printf '%q ' "${IBVS_CMD[@]}")
cat >"$OUT/slurm/shard.sh" <<JOB
#!/usr/bin/env bash
# Array task: one shard of $(printf '%q' "$SWEEP").
set -u
k=\${SLURM_ARRAY_TASK_ID:?not run as an array task}
exec $cmd batch $(printf '%q' "$SWEEP") --out $(printf '%q' "$OUT")/shard_\$k --shard \$k/$N --jobs 1
JOB
shards=""
for ((k = 0; k < N; k++)); do shards+=" $(printf '%q' "$OUT/shard_$k")"; done
cat >"$OUT/slurm/merge.sh" <<JOB
#!/usr/bin/env bash
# Merge of the $N shards into $(printf '%q' "$OUT").
exec $cmd merge$shards --out $(printf '%q' "$OUT")
JOB
chmod +x "$OUT/slurm/shard.sh" "$OUT/slurm/merge.sh"

name=ibvs_$(basename "$SWEEP" .yaml)
array=$(sbatch --parsable --job-name="$name" --array="0-$((N - 1))" --ntasks=1 --cpus-per-task=1 \
  --output="$OUT/slurm/shard_%a.log" --chdir="$OUT" "${EXTRA[@]}" "$OUT/slurm/shard.sh")
array=${array%%;*}
merge=$(sbatch --parsable --job-name="${name}_merge" --dependency="afterany:$array" --ntasks=1 \
  --output="$OUT/slurm/merge.log" --chdir="$OUT" "${EXTRA[@]}" "$OUT/slurm/merge.sh")
merge=${merge%%;*}
echo "$0: array job $array ($N shards), merge job $merge; results in $OUT/summary.csv" >&2
echo "$array $merge"
