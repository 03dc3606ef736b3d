#!/usr/bin/env bash
# Checks of scripts/plot_run.py on short runs: every figure is written as a real PNG, the
# figures that lack data are skipped, bad input fails with a message, and the numbers the
# script computes from log.csv (--summary) agree with metrics.json.
# Usage: test_plot_run.sh IBVS_BINARY WORK_DIR
set -uo pipefail
IBVS="$1"
WORK="$2"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
PLOT="$ROOT/scripts/plot_run.py"
rm -rf "$WORK" && mkdir -p "$WORK"
source "$(dirname "${BASH_SOURCE[0]}")/plot_test_lib.sh"

require_matplotlib

# 1. A short §3.8.3 run (adjustment law on) on a small camera with the thesis field of view:
#    the target starts near the border, so a few frames are lost and SF is finite.
SMALL=(--set camera.width=240 --set camera.height=240 --set camera.pixel_size_m=1.6333333e-5
       --set duration_s=2)
RUN="$WORK/run"
"$IBVS" run "$ROOT/scenarios/thesis/nmpc_adaptive.yaml" "${SMALL[@]}" --out "$RUN" >/dev/null \
  || fail "ibvs run"
out=$("$PY" "$PLOT" "$RUN" 2>&1) && pass "plot_run exit 0" || fail "plot_run: $out"
for f in features trajectory_3d inputs attitude image_points observer scaling_factor status; do
  png="$RUN/plots/$f.png"
  if is_png "$png"; then pass "$f.png"; else fail "$f.png missing, not a PNG or too small"; fi
  grep -qF "$png" <<<"$out" || fail "$f.png not in the printed list"
done

# 2. Deterministic output: a second invocation writes byte-identical files.
"$PY" "$PLOT" "$RUN" --out "$WORK/plots2" >/dev/null 2>&1 || fail "second plot_run"
diff -rq "$RUN/plots" "$WORK/plots2" >/dev/null && pass "identical PNGs" || fail "PNGs differ"

# 3. --summary (numbers computed from log.csv) agrees with metrics.json.
summary=$("$PY" "$PLOT" "$RUN" --summary --no-plots 2>&1) || fail "--summary: $summary"
if "$PY" - "$RUN/metrics.json" "$summary" <<'PYEOF'
import json, math, sys
metrics = json.load(open(sys.argv[1]))
got = {line.split()[0]: line.split()[1:] for line in sys.argv[2].splitlines() if line.strip()}
errors = []
def close(name, a, b, tol):
    b = math.nan if b is None else b
    if not ((math.isnan(a) and math.isnan(b)) or abs(a - b) <= tol):
        errors.append(f"{name}: summary {a} vs metrics.json {b}")
for i, (a, b) in enumerate(zip(got["final_feature_error"], metrics["final_feature_error"])):
    close(f"final_feature_error[{i}]", float(a), b, 1e-6)
close("frames_target_lost", float(got["frames_target_lost"][0]), metrics["frames_target_lost"], 0)
for key in ("max_abs_roll_cmd_rad", "max_abs_pitch_cmd_rad"):
    close(key, float(got[key][0]), metrics[key], 1e-6)
if metrics["frames_target_lost"] == 0 or metrics["final_feature_error"][0] is None:
    errors.append("test run should lose a few frames and measure at the end")
print("\n".join(errors) or "summary matches metrics.json:", got)
sys.exit(1 if errors else 0)
PYEOF
then pass "summary vs metrics.json"; else fail "summary vs metrics.json"; fi

# 4. A run without a camera (attitude square wave): the image figure is skipped with a note.
"$IBVS" run "$ROOT/scenarios/thesis/attitude_pd.yaml" --set duration_s=1 --out "$WORK/pd" \
  >/dev/null || fail "ibvs run attitude_pd"
out=$("$PY" "$PLOT" "$WORK/pd" 2>&1) || fail "plot_run attitude_pd: $out"
grep -q "skipping image_points.png" <<<"$out" && [[ ! -e "$WORK/pd/plots/image_points.png" ]] &&
  is_png "$WORK/pd/plots/attitude.png" && pass "no-camera run" || fail "no-camera run: $out"

# 5. Bad input: non-zero exit and a message naming the problem.
mkdir -p "$WORK/empty"
err=$("$PY" "$PLOT" "$WORK/empty" 2>&1) && fail "missing log.csv accepted" ||
  { grep -q "log.csv: no such file" <<<"$err" && pass "missing log.csv" || fail "message: $err"; }
mkdir -p "$WORK/bad" && cp "$RUN/scenario.yaml" "$WORK/bad/"
awk -F, -v OFS=, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "theta_d") c = i }
                  { $c = ""; sub(",,", ","); print }' "$RUN/log.csv" > "$WORK/bad/log.csv"
head -1 "$WORK/bad/log.csv" | grep -q theta_d && fail "malformed log still has theta_d"
err=$("$PY" "$PLOT" "$WORK/bad" 2>&1) && fail "log without theta_d accepted" ||
  { grep -q "lacks required column(s): theta_d" <<<"$err" && pass "missing column" ||
    fail "message: $err"; }

if [[ $failures -gt 0 ]]; then echo "$failures failure(s)"; exit 1; fi
echo "all plot_run checks passed"
