#!/usr/bin/env bash
# Checks of scripts/plot_batch.py and scripts/mc_report.py on the smoke sweep (8 short runs, 2
# controllers): every figure is a real PNG and printed, output is deterministic, bad input fails
# with a message, and the report's numbers (runs, unknown outcomes, converged, target lost, FOV
# violations, largest final position error per controller) equal those computed here from
# summary.csv with awk. The outcome arithmetic is checked on fabricated folders by
# test_mc_report.py.
# Usage: test_plot_batch.sh IBVS_BINARY WORK_DIR
set -uo pipefail
IBVS="$1"
WORK="$2"
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
PLOT="$ROOT/scripts/plot_batch.py"
REPORT="$ROOT/scripts/mc_report.py"
rm -rf "$WORK" && mkdir -p "$WORK"
source "$(dirname "${BASH_SOURCE[0]}")/plot_test_lib.sh"

require_matplotlib

# 1. The smoke batch.
B="$WORK/b"
"$IBVS" batch "$ROOT/scenarios/sweeps/smoke.yaml" --out "$B" --jobs 2 >"$WORK/batch.log" 2>&1 ||
  fail "ibvs batch smoke.yaml: $(tail -3 "$WORK/batch.log")"
[[ -f "$B/summary.csv" ]] || { echo "FAIL: no summary.csv"; exit 1; }

# 2. plot_batch.py: the figures exist, are PNGs and are printed.
out=$("$PY" "$PLOT" "$B" 2>&1) && pass "plot_batch exit 0" || fail "plot_batch: $out"
for f in convergence_rate convergence_time_hist final_position_error_hist fov_margin_hist \
         scatter_initial.position_ned_0 scatter_initial.position_ned_1 \
         scatter_initial.position_ned_2 timing; do
  png="$B/plots/$f.png"
  if is_png "$png"; then pass "$f.png"; else fail "$f.png missing, not a PNG or too small"; fi
  grep -qF "$png" <<<"$out" || fail "$f.png not in the printed list"
done
# Deterministic: a second invocation writes byte-identical files.
"$PY" "$PLOT" "$B" --out "$WORK/plots2" >/dev/null 2>&1 || fail "second plot_batch"
diff -rq "$B/plots" "$WORK/plots2" >/dev/null && pass "identical PNGs" || fail "PNGs differ"

# 3. mc_report.py: report + figures next to it, deterministic; the gallery's run plots come
#    from plot_run.py on the real run folders.
MD="$WORK/rep/report.md"
out=$("$PY" "$REPORT" "$MD" "$B" 2>&1) && pass "mc_report exit 0" || fail "mc_report: $out"
for f in success_rate outcomes settle_time final_position_error fov_margin success_map; do
  png="$WORK/rep/report_$f.png"
  is_png "$png" && pass "report_$f.png" || fail "report_$f.png missing, not a PNG or too small"
  grep -qF "($(basename "$png"))" "$MD" || fail "report does not link report_$f.png"
done
gallery_png=$(grep -oE 'report_gallery/[^)]*/trajectory_3d\.png' "$MD" | head -1)
[[ -n "$gallery_png" ]] && is_png "$WORK/rep/$gallery_png" && pass "gallery plot $gallery_png" ||
  fail "no gallery plot from plot_run.py linked in the report"
grep -qE '^   - re-run: `build/ibvs run scenarios/thesis/nmpc.yaml --set ' "$MD" &&
  pass "gallery re-run command" || fail "no re-run command in the gallery"
"$PY" "$REPORT" "$WORK/rep2/report.md" "$B" >/dev/null 2>&1 || fail "second mc_report"
diff -rq "$WORK/rep" "$WORK/rep2" >/dev/null && pass "identical report" || fail "report differs"

# 4. Content: per controller.type, the report's rows equal the numbers from summary.csv: runs
#    and unknown outcomes (Outcomes table); target lost, margin < 0, largest final position
#    error and converged-at-the-last-step (Rates table). Columns located by header name; the
#    CSV's quoted list fields ("[x, y, z]") contain commas and are not needed here, so sed
#    replaces each by a placeholder before splitting on commas.
expected=$(sed -E 's/"[^"]*"/Q/g' "$B/summary.csv" | awk -F, '
  NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
  { g = $c["controller.type"]; n[g]++; if ($c["converged"] == "true") k[g]++
    if ($c["outcome"] == "" && $c["status"] == "completed") unk[g]++
    if ($c["frames_target_lost"] + 0 > 0 || $c["time_target_lost_s"] + 0 > 0) lost[g]++
    if ($c["min_fov_margin_px"] != "" && $c["min_fov_margin_px"] + 0 < 0) neg[g]++
    e = $c["final_position_error_m"]; if (e != "" && (!(g in emax) || e + 0 > emax[g])) emax[g] = e + 0
    if (!(g in seen)) { seen[g] = 1; order[++m] = g } }
  END { for (j = 1; j <= m; j++) { g = order[j]
          printf "%s %d %d %d %d %d %.3g\n", g, n[g], unk[g], k[g], lost[g], neg[g], emax[g] } }
')
[[ $(wc -l <<<"$expected") -eq 2 ]] || fail "expected two controllers in summary.csv: $expected"
while read -r g n unk k lost neg emax; do
  rows=$(grep -F "| b controller.type=$g |" "$MD")
  [[ $(wc -l <<<"$rows") -eq 2 ]] || { fail "no two report rows for controller.type=$g"; continue; }
  # Outcomes: | label | runs | success | rate | 8 outcomes | failed | unknown |
  got=$(head -1 <<<"$rows" | awk -F'|' '{ gsub(/ /, "", $3); gsub(/ /, "", $15); print $3, $15 }')
  [[ "$got" == "$n $unk" ]] && pass "outcome row $g: runs, unknown $got" ||
    fail "outcome row $g: got '$got', summary.csv gives '$n $unk'"
  # Rates: | label | crash | never | re-acquired (…; lost: L) | settle | frames | e m/p/max | neg | conv |
  got=$(tail -1 <<<"$rows" | awk -F'|' '{ match($5, /lost: [0-9]+/); l = substr($5, RSTART + 6, RLENGTH - 6)
                                          split($8, e, " / "); gsub(/ /, "", e[3]); gsub(/ /, "", $9)
                                          gsub(/ /, "", $10); print l, $9, e[3], $10 }')
  want="$lost $neg $emax $k"
  [[ "$got" == "$want" ]] && pass "rates row $g: $got" ||
    fail "rates row $g: got '$got', summary.csv gives '$want'"
done <<<"$expected"
total=$(($(wc -l <"$B/summary.csv") - 1))
grep -qF "\`b\`: base \`scenarios/thesis/nmpc.yaml\`, $total runs" "$MD" && pass "runs total $total" ||
  fail "report does not state $total runs"

# 5. Bad input: non-zero exit and a message naming the problem.
mkdir -p "$WORK/empty"
err=$("$PY" "$PLOT" "$WORK/empty" 2>&1) && fail "missing summary accepted" ||
  { grep -q "summary.csv: no such file" <<<"$err" && pass "missing summary.csv" ||
    fail "message: $err"; }
err=$("$PY" "$REPORT" "$WORK/r.md" "$WORK/empty" 2>&1) && fail "mc_report: missing summary accepted" ||
  { grep -q "summary.csv: no such file" <<<"$err" && pass "mc_report: missing summary.csv" ||
    fail "message: $err"; }
mkdir -p "$WORK/bad"
sed '1s/,converged,/,convergd,/' "$B/summary.csv" > "$WORK/bad/summary.csv"
err=$("$PY" "$PLOT" "$WORK/bad" 2>&1) && fail "summary without converged accepted" ||
  { grep -q "lacks required column(s): converged" <<<"$err" && pass "missing column" ||
    fail "message: $err"; }
head -1 "$B/summary.csv" > "$WORK/bad/summary.csv"
err=$("$PY" "$PLOT" "$WORK/bad" 2>&1) && fail "summary without rows accepted" ||
  { grep -q "no data rows" <<<"$err" && pass "no data rows" || fail "message: $err"; }

if [[ $failures -gt 0 ]]; then echo "$failures failure(s)"; exit 1; fi
echo "all plot_batch checks passed"
