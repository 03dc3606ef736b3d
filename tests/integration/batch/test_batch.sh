#!/usr/bin/env bash
# Batch runner end to end on the smoke sweep (8 runs): outputs and summary, kill half-way +
# resume giving the same summary byte for byte, two shards + merge giving it too, worker
# processes giving the outputs of stand-alone runs, and a worker killed inside a run.
# Usage: test_batch.sh WORK_DIR SWEEP.yaml CMD...   (CMD: the prefix of `batch`/`merge`,
# e.g. `build/ibvs` or `ibvs_batch_driver --ibvs build/ibvs`)
set -uo pipefail
WORK="$1"; SWEEP="$2"; shift 2
CMD=("$@")
rm -rf "$WORK" && mkdir -p "$WORK"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
pass() { echo "ok: $*"; }
count_done() { compgen -G "$1/runs/*/metrics.json" | wc -l; }

# 1. The whole sweep, two runs at a time.
"${CMD[@]}" batch "$SWEEP" --out "$WORK/full" --jobs 2 >"$WORK/full.out" 2>"$WORK/full.err"
rc=$?
[[ $rc -eq 0 ]] && pass "batch exit 0" || { fail "batch rc=$rc"; cat "$WORK/full.err"; }
n=$(count_done "$WORK/full")
[[ $n -eq 8 ]] && pass "8 runs with metrics.json" || fail "$n runs with metrics.json (expected 8)"
for id in r0000 r0003 r0007; do
  for f in scenario.yaml log.csv metrics.json ibvs.log; do
    [[ -e "$WORK/full/runs/$id/$f" ]] || fail "missing runs/$id/$f"
  done
done
S="$WORK/full/summary.csv"
[[ $(wc -l <"$S") -eq 9 ]] && pass "summary: header + 8 rows" || fail "summary lines: $(wc -l <"$S")"
head -1 "$S" | grep -qx "id,controller.type,initial.position_ned,status,converged,convergence_time_s,final_position_error_m,final_yaw_error_rad,min_fov_margin_px,frames_target_lost,solver_failures,outcome,success,impacts,min_altitude_m,max_speed_mps,time_target_lost_s,reacquisitions,settle_time_s,frames_target_lost_outside_image,frames_target_lost_small_discs,frames_target_lost_in_image,loss_events,max_reacquisitions_per_loss_event" \
  && pass "summary header" || fail "summary header: $(head -1 "$S")"
ids=$(tail -n +2 "$S" | cut -d, -f1 | tr '\n' ' ')
[[ "$ids" == "r0000 r0001 r0002 r0003 r0004 r0005 r0006 r0007 " ]] && pass "ids in order" || fail "ids: $ids"
[[ $(grep -c ',nmpc,' "$S") -eq 4 && $(grep -c ',empc,' "$S") -eq 4 ]] && pass "4 nmpc + 4 empc" \
  || fail "controller column"
[[ $(grep -c ',completed,' "$S") -eq 8 ]] && pass "all completed" || fail "status column"
# The target is seen at 240 px: a positive FOV margin in every run (min_fov_margin_px).
bad=$(tail -n +2 "$S" | awk -F'"' '{print $3}' | awk -F, '!($7 > 0)' | wc -l)
[[ $bad -eq 0 ]] && pass "target detected in every run" || fail "$bad runs without a FOV margin"
[[ $(wc -l <"$WORK/full/timing.csv") -eq 9 ]] && head -1 "$WORK/full/timing.csv" | grep -qx "id,wall_time_s,realtime_factor" \
  && pass "timing.csv" || fail "timing.csv"
grep -q "8/8 done, 0 failed" "$WORK/full.err" && grep -q "ETA" "$WORK/full.err" && pass "progress lines" \
  || fail "progress lines"
find "$WORK/full" -name '*.partial*' | grep -q . && fail "partial files left" || pass "no partial files"
# The override reached the run: its resolved scenario has the camera and controller.
grep -q "type: empc" "$WORK/full/runs/r0004/scenario.yaml" && grep -q "width: 240" "$WORK/full/runs/r0004/scenario.yaml" \
  && pass "overrides applied" || fail "overrides not in runs/r0004/scenario.yaml"

# 2. Rerun into the same folder: nothing runs, same summary.
cp "$S" "$WORK/summary.first"
"${CMD[@]}" batch "$SWEEP" --out "$WORK/full" --jobs 2 >/dev/null 2>"$WORK/again.err" || fail "rerun rc"
grep -q "8 already complete, 0 to run" "$WORK/again.err" && pass "rerun skips complete runs" || fail "rerun: $(head -1 "$WORK/again.err")"
cmp -s "$S" "$WORK/summary.first" && pass "rerun summary identical" || fail "rerun summary differs"

# 3. Kill a batch half-way (SIGKILL: no clean-up by the batch), then resume. Nothing here depends
#    on the machine's speed: once 3 runs are complete the batch and its runs are frozen
#    (SIGSTOP), so the count k is exact; then the batch is killed and its runs are let go
#    (SIGCONT). They must die with the batch (PR_SET_PDEATHSIG): if they kept going they would
#    complete, so the count after they are all gone must still be k.
# /proc/PID/stat of a process: "STATE STARTTIME" (the start time tells a reused PID apart); empty
# when it is gone.
pstat() {
  local s f
  read -r s 2>/dev/null <"/proc/$1/stat" || return 0
  read -ra f <<<"${s##*) }"
  echo "${f[0]} ${f[19]}"
}
alive() {  # alive PID STARTTIME: the same process, not a zombie
  local st
  read -r -a st <<<"$(pstat "$1")"
  [[ ${#st[@]} -eq 2 && ${st[1]} == "$2" && ${st[0]} != [ZX] ]]
}
frozen() {  # every thread of PID is stopped (or the process is gone or a zombie)
  local t s
  for t in /proc/"$1"/task/*/stat; do
    read -r s 2>/dev/null <"$t" || continue
    s=${s##*) }
    [[ ${s:0:1} == [TtZX] ]] || return 1
  done
}
children() {  # PIDs whose parent is $1
  local f s p
  for f in /proc/[0-9]*/stat; do
    read -r s 2>/dev/null <"$f" || continue
    read -r _ p _ <<<"${s##*) }"
    [[ $p == "$1" ]] && { f=${f#/proc/}; echo "${f%/stat}"; }
  done
}
R="$WORK/resume"
"${CMD[@]}" batch "$SWEEP" --out "$R" --jobs 2 >/dev/null 2>"$WORK/killed.err" &
pid=$!
read -r _ pid_start <<<"$(pstat "$pid")"
while alive "$pid" "$pid_start" && [[ $(count_done "$R" 2>/dev/null) -lt 3 ]]; do sleep 0.05; done
kill -STOP "$pid" 2>/dev/null
until frozen "$pid"; do sleep 0.01; done  # stopped: it starts no more runs
runs=()
for c in $(children "$pid"); do
  read -r state st <<<"$(pstat "$c")"
  [[ -n $st && $state != [ZX] ]] && { runs+=("$c:$st"); kill -STOP "$c" 2>/dev/null; }
done
for r in "${runs[@]}"; do until frozen "${r%%:*}"; do sleep 0.01; done; done
k=$(count_done "$R")
kill -9 "$pid"; wait "$pid" 2>/dev/null
for r in "${runs[@]}"; do alive "${r%%:*}" "${r#*:}" && kill -CONT "${r%%:*}" 2>/dev/null; done
for r in "${runs[@]}"; do while alive "${r%%:*}" "${r#*:}"; do sleep 0.05; done; done
[[ $(count_done "$R") -eq $k ]] && pass "runs stopped with the batch (${#runs[@]} were running)" \
  || fail "runs kept going after the batch died ($k complete at the kill, $(count_done "$R") now)"
if [[ $k -ge 8 ]]; then fail "batch finished before it was killed (test inconclusive)"; fi
[[ -e "$R/summary.csv" ]] && fail "killed batch left a summary.csv" || pass "no summary after kill ($k/8 done)"
incomplete=0
for d in "$R"/runs/*/; do
  [[ -e "$d/metrics.json" ]] && continue
  incomplete=$((incomplete + 1))
  # A run renames its outputs into place when it ends, metrics.json last (written before the
  # renames): one killed inside that commit may have log.csv or scenario.yaml, never without its
  # metrics already written.
  for f in log.csv scenario.yaml; do
    [[ -e "$d/$f" && ! -e "$d/metrics.partial.json" ]] && fail "unfinished $d has $f before its metrics"
  done
done
pass "$incomplete started runs left unfinished, none looks complete"
"${CMD[@]}" batch "$SWEEP" --out "$R" --jobs 2 >/dev/null 2>"$WORK/resumed.err"
rc=$?
[[ $rc -eq 0 ]] && pass "resume exit 0" || fail "resume rc=$rc"
grep -q "$k already complete, $((8 - k)) to run" "$WORK/resumed.err" && pass "resume ran only the $((8 - k)) missing runs" \
  || fail "resume: $(head -1 "$WORK/resumed.err")"
cmp -s "$R/summary.csv" "$S" && pass "resumed summary byte-identical" || { fail "resumed summary differs"; diff "$R/summary.csv" "$S"; }
cmp -s "$R/runs/r0005/log.csv" "$WORK/full/runs/r0005/log.csv" && pass "resumed log.csv identical" || fail "log.csv differs"

# 4. Two shards (concurrently, one job each) and the merge.
"${CMD[@]}" batch "$SWEEP" --out "$WORK/shard_0" --shard 0/2 --jobs 1 >/dev/null 2>"$WORK/s0.err" &
p0=$!
"${CMD[@]}" batch "$SWEEP" --out "$WORK/shard_1" --shard 1/2 --jobs 1 >/dev/null 2>"$WORK/s1.err" &
p1=$!
wait $p0 && wait $p1 && pass "shards exit 0" || fail "shards: $(cat "$WORK/s0.err" "$WORK/s1.err")"
[[ $(cut -d, -f1 "$WORK/shard_1/summary.csv" | tail -n +2 | tr '\n' ' ') == "r0001 r0003 r0005 r0007 " ]] \
  && pass "shard 1/2 holds the odd runs" || fail "shard 1/2 rows"
"${CMD[@]}" merge "$WORK/shard_1" "$WORK/shard_0" --out "$WORK/merged" >/dev/null || fail "merge rc"
cmp -s "$WORK/merged/summary.csv" "$S" && pass "merged summary byte-identical" || { fail "merged summary differs"; diff "$WORK/merged/summary.csv" "$S"; }
"${CMD[@]}" merge "$WORK/shard_1" --out "$WORK/merged_half" >/dev/null 2>"$WORK/half.err"
[[ $? -eq 1 ]] && grep -q "4 runs missing: r0000 r0002 r0004 r0006" "$WORK/half.err" && pass "merge reports missing runs" \
  || fail "merge of one shard: $(cat "$WORK/half.err")"

# 5. Invalid sweeps: exit 2 naming the file, line and key, before running anything.
printf 'base: %s\ngrid:\n  camera.widht: [240]\n' "$(dirname "$SWEEP")/../thesis/nmpc.yaml" >"$WORK/bad.yaml"
err=$("${CMD[@]}" batch "$WORK/bad.yaml" --out "$WORK/bad" 2>&1 >/dev/null); rc=$?
[[ $rc -eq 2 ]] && grep -q "bad.yaml:3: grid key 'camera.widht'" <<<"$err" && pass "invalid key rejected" \
  || fail "invalid key: rc=$rc $err"
[[ -e "$WORK/bad/runs" ]] && fail "invalid sweep created runs/" || pass "nothing created for an invalid sweep"
err=$("${CMD[@]}" batch "$SWEEP" --out "$WORK/full" --shard 0/2 2>&1 >/dev/null); rc=$?
[[ $rc -eq 2 ]] && grep -q "batch.json differs" <<<"$err" && pass "other shard into the same folder refused" \
  || fail "shard mismatch: rc=$rc $err"

# 6. Worker processes give the outputs of stand-alone runs: `ibvs run` with a run's overrides
#    (from batch.json) writes the same log.csv, and a --process-per-run batch the same summary
#    and logs as the worker batch of section 1.
IBVS="${CMD[-1]}"
SWEEP_BASE=$(/usr/bin/python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["base"])' "$WORK/full/batch.json")
for id in r0002 r0005; do
  mapfile -t sets < <(/usr/bin/python3 -c 'import json, sys
m = json.load(open(sys.argv[1]))
for r in m["runs"]:
    if r["id"] == sys.argv[2]:
        for o in r["overrides"]: print("--set=" + o)' "$WORK/full/batch.json" "$id")
  "$IBVS" run "$SWEEP_BASE" "${sets[@]}" --out "$WORK/alone_$id" >/dev/null 2>&1 || fail "stand-alone $id rc"
  cmp -s "$WORK/alone_$id/log.csv" "$WORK/full/runs/$id/log.csv" && pass "$id: worker log.csv = stand-alone run's" \
    || fail "$id: worker log.csv differs from a stand-alone run's"
done
"${CMD[@]}" batch "$SWEEP" --out "$WORK/ppr" --jobs 2 --process-per-run >/dev/null 2>"$WORK/ppr.err" || fail "process-per-run rc"
cmp -s "$WORK/ppr/summary.csv" "$S" && pass "process-per-run summary identical" || fail "process-per-run summary differs"
same=0
for d in "$WORK"/full/runs/*/; do cmp -s "$d/log.csv" "$WORK/ppr/runs/$(basename "$d")/log.csv" && same=$((same + 1)); done
[[ $same -eq 8 ]] && pass "process-per-run logs identical (8)" || fail "process-per-run: $same of 8 logs identical"

# 7. A worker that dies during a run loses that run only: freeze the worker, and once it is
#    inside a run (the run's ibvs.log exists, its metrics.json does not yet) kill it. The batch reports the
#    run failed with the signal, a new worker runs the rest, and a resume completes the sweep.
K="$WORK/crash"
"${CMD[@]}" batch "$SWEEP" --out "$K" --jobs 1 >/dev/null 2>"$WORK/crash.err" &
pid=$!
read -r _ pid_start <<<"$(pstat "$pid")"
victim=""
while [[ -z $victim ]] && alive "$pid" "$pid_start"; do
  w=$(children "$pid" | head -1)
  if [[ -n $w ]] && kill -STOP "$w" 2>/dev/null; then
    until frozen "$w"; do sleep 0.01; done
    for d in "$K"/runs/*/; do
      [[ -e "$d/metrics.json" ]] && continue
      [[ -e "$d/ibvs.log" ]] && victim=$(basename "$d")  # the worker opens it when the run starts
    done
    if [[ -n $victim && $(count_done "$K") -ge 2 ]]; then kill -9 "$w"; else victim=""; kill -CONT "$w"; fi
  fi
  sleep 0.05
done
wait "$pid"; rc=$?
[[ -n $victim ]] || fail "no worker was caught inside a run (test inconclusive)"
[[ $rc -eq 1 ]] && pass "batch with a killed worker exits 1" || fail "batch with a killed worker: rc=$rc"
grep -q "$victim: signal Killed (the worker process died during this run)" "$WORK/crash.err" \
  && pass "the killed run ($victim) is reported with the signal" || fail "crash report: $(tail -3 "$WORK/crash.err")"
[[ $(grep -c ',failed,' "$K/summary.csv") -eq 1 && $(grep -c ',completed,' "$K/summary.csv") -eq 7 ]] \
  && pass "one run failed, the other 7 completed" || fail "after the crash: $(cut -d, -f1-2 "$K/summary.csv" | tr '\n' ' ')"
"${CMD[@]}" batch "$SWEEP" --out "$K" --jobs 1 >/dev/null 2>&1 && cmp -s "$K/summary.csv" "$S" \
  && pass "resume after the crash: summary identical" || fail "resume after the crash"

# 8. A run that stops with an error inside a worker (a numerical-health stop, exit 3) is reported
#    like a stand-alone one, and the runs after it in the same worker are unaffected: the same
#    summary and logs as one process per run.
printf 'base: %s\nset:\n  duration_s: 0.3\n  camera: {width: 160, height: 160, pixel_size_m: 2.45e-5}\n  faults.inject_nan.stage: command\ngrid:\n  faults.inject_nan.at_s: [0.1, 100, 0.1, 100]\n' \
  "$SWEEP_BASE" >"$WORK/nan.yaml"
for mode in worker ppr; do
  extra=(); [[ $mode == ppr ]] && extra=(--process-per-run)
  "${CMD[@]}" batch "$WORK/nan.yaml" --out "$WORK/nan_$mode" --jobs 1 "${extra[@]}" >/dev/null 2>"$WORK/nan_$mode.err"
  [[ $? -eq 1 ]] && grep -q "r0002: exit 3" "$WORK/nan_$mode.err" && pass "$mode: the stopped runs are reported (exit 3)" \
    || fail "$mode: $(tail -3 "$WORK/nan_$mode.err")"
done
cmp -s "$WORK/nan_worker/summary.csv" "$WORK/nan_ppr/summary.csv" && pass "summary after stops: worker = process per run" \
  || fail "summary after stops differs"
for id in r0000 r0001 r0002 r0003; do
  cmp -s "$WORK/nan_worker/runs/$id/log.csv" "$WORK/nan_ppr/runs/$id/log.csv" || fail "$id: log.csv differs after a stop"
done

# 9. A run whose camera asks for another render thread count than its worker already renders
#    with (Mesa reads LP_NUM_THREADS once per process) is handed to a new worker: r0001 and
#    r0003 each start one; the logs are those of one process per run.
printf 'base: %s\nset:\n  duration_s: 0.3\n  camera: {width: 160, height: 160, pixel_size_m: 2.45e-5}\ngrid:\n  camera.render_threads: [0, 1, 1, 0]\n' \
  "$SWEEP_BASE" >"$WORK/threads.yaml"
for mode in worker ppr; do
  extra=(); [[ $mode == ppr ]] && extra=(--process-per-run)
  "${CMD[@]}" batch "$WORK/threads.yaml" --out "$WORK/threads_$mode" --jobs 1 "${extra[@]}" >/dev/null 2>"$WORK/threads_$mode.err" \
    || fail "$mode: render-thread sweep rc: $(tail -3 "$WORK/threads_$mode.err")"
done
n=$(grep -c "a worker handed a run back" "$WORK/threads_worker.err")
[[ $n -eq 2 ]] && pass "two runs handed to new workers for their render threads" || fail "$n runs handed back (expected 2)"
same=0
for id in r0000 r0001 r0002 r0003; do
  cmp -s "$WORK/threads_worker/runs/$id/log.csv" "$WORK/threads_ppr/runs/$id/log.csv" && same=$((same + 1))
done
[[ $same -eq 4 ]] && cmp -s "$WORK/threads_worker/summary.csv" "$WORK/threads_ppr/summary.csv" \
  && pass "render-thread sweep: worker = process per run" || fail "render-thread sweep: $same of 4 logs identical"

if [[ $failures -gt 0 ]]; then echo "$failures check(s) failed"; exit 1; fi
echo "all batch checks passed"
