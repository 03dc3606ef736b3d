#!/usr/bin/env bash
# End-to-end checks of the `ibvs` CLI contract (src/README.md, "CLI" and "Output folder"): exit
# codes, error messages, output files, atomic writes, determinism.
# Usage: test_cli.sh IBVS_BINARY WORK_DIR
set -uo pipefail
IBVS="$1"
WORK="$2"
rm -rf "$WORK" && mkdir -p "$WORK"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
pass() { echo "ok: $*"; }

# Small, fast runs: 160x160 camera with the thesis field of view, 0.3 s.
SMALL=(--set camera.width=160 --set camera.height=160 --set camera.pixel_size_m=2.45e-5
       --set duration_s=0.3)

# 1. --help documents the run command and its options.
if "$IBVS" run --help | grep -q -- "--set" && "$IBVS" --help | grep -q "run"; then
  pass "help"; else fail "help"; fi

# 2. Invalid input: exit code 2 and a message naming the source, the key and the expectation.
expect_error() {  # expect_error NAME PATTERN ARGS...
  local name="$1" pattern="$2"; shift 2
  local err rc
  err=$("$IBVS" run "$@" --out "$WORK/err" 2>&1 >/dev/null); rc=$?
  if [[ $rc -eq 2 ]] && grep -q -- "$pattern" <<<"$err"; then pass "$name"
  else fail "$name: rc=$rc, message: $err"; fi
}
expect_error "unknown key" "unknown key 'camera.widht'" --set camera.widht=3
expect_error "bad type" "key 'camera.width': expected an integer" --set camera.width=wide
expect_error "bad value" "key 'vehicle.mass_kg': expected a number > 0" --set vehicle.mass_kg=-1
expect_error "missing file" "/no/such.yaml: cannot read" /no/such.yaml
printf 'camera:\n  focal_length_m: 0\n' > "$WORK/bad.yaml"
expect_error "bad file" "bad.yaml:2: key 'camera.focal_length_m'" "$WORK/bad.yaml"
if [[ -e "$WORK/err/metrics.json" ]]; then fail "invalid input wrote metrics.json"; fi

# 3. A run writes the contract files, one log row per outer step, frames with --frames.
"$IBVS" run "${SMALL[@]}" --frames --out "$WORK/a" >/dev/null || fail "run a"
for f in scenario.yaml log.csv metrics.json frames/000000.png frames/000009.png; do
  [[ -e "$WORK/a/$f" ]] || fail "missing $f"
done
rows=$(($(wc -l < "$WORK/a/log.csv") - 1))
[[ $rows -eq 10 ]] && pass "10 log rows" || fail "log rows: $rows (expected 10)"
head -1 "$WORK/a/log.csv" | grep -q "^t,x,y,z,roll,pitch,yaw," && pass "log header" || fail "log header"
grep -q '"converged"' "$WORK/a/metrics.json" && pass "metrics keys" || fail "metrics keys"
ls -a "$WORK/a" | grep -q partial && fail "partial files left" || pass "no partial files"

# 3b. --set before the scenario path: each --set takes one value.
"$IBVS" run --set duration_s=0.06 --set camera.width=160 "$WORK/a/scenario.yaml" --out "$WORK/order" >/dev/null \
  && [[ $(($(wc -l < "$WORK/order/log.csv") - 1)) -eq 2 ]] && pass "--set before the scenario" || fail "--set before the scenario"

# 3c. --video and --overlay: an MP4 and colour frames with the overlay, nothing left partial.
"$IBVS" run "${SMALL[@]}" --set output.frames_every=5 --frames --video --overlay --out "$WORK/v" >/dev/null || fail "run v"
[[ -s "$WORK/v/video.mp4" ]] && head -c 12 "$WORK/v/video.mp4" | grep -q ftyp && pass "video.mp4" || fail "video.mp4"
[[ $(ls "$WORK/v/frames" | wc -l) -eq 2 ]] && pass "frames_every=5 writes 2 of 10 frames" || fail "frame decimation"
# PNG colour type (byte 25): 2 = RGB with the overlay, 0 = grey without.
[[ $(od -An -tu1 -j25 -N1 "$WORK/v/frames/000000.png" | tr -d ' ') -eq 2 ]] && pass "overlay frames in colour" || fail "overlay colour"
[[ $(od -An -tu1 -j25 -N1 "$WORK/a/frames/000000.png" | tr -d ' ') -eq 0 ]] && pass "plain frames grey" || fail "plain frames grey"
ls -a "$WORK/v" | grep -q partial && fail "partial files left (video)" || pass "no partial files (video)"
# 3d. Images and video go through the media module (src/io/media.hpp): without it a run asked
#     for frames fails at once (exit 2, naming the module), and one without frames does not
#     need it; the binary itself does not load OpenCV's codec libraries.
err=$(IBVS_MEDIA_MODULE="$WORK/no_such_media.so" "$IBVS" run "${SMALL[@]}" --frames --out "$WORK/nomedia" 2>&1 >/dev/null); rc=$?
[[ $rc -eq 2 ]] && grep -q "cannot load the media module '$WORK/no_such_media.so'" <<<"$err" \
  && pass "missing media module: exit 2 naming it" || fail "missing media module: rc=$rc $err"
[[ -e "$WORK/nomedia/log.csv" || -e "$WORK/nomedia/metrics.json" ]] && fail "missing media module: outputs written" \
  || pass "missing media module: nothing looks complete"
IBVS_MEDIA_MODULE="$WORK/no_such_media.so" "$IBVS" run "${SMALL[@]}" --out "$WORK/nomedia2" >/dev/null 2>&1 \
  && pass "a run without frames needs no media module" || fail "a run without frames needed the media module"
ldd "$IBVS" | grep -qE "libopencv_(imgcodecs|videoio)" && fail "ibvs links OpenCV's codec libraries" \
  || pass "ibvs does not link imgcodecs/videoio"

# 4. Determinism: same scenario and seed → byte-identical log.csv and frames.
"$IBVS" run "${SMALL[@]}" --frames --out "$WORK/b" >/dev/null || fail "run b"
cmp -s "$WORK/a/log.csv" "$WORK/b/log.csv" && pass "log.csv identical" || fail "log.csv differs"
diff -rq "$WORK/a/frames" "$WORK/b/frames" >/dev/null && pass "frames identical" || fail "frames differ"

# 5. The resolved scenario.yaml re-runs to the same log.
"$IBVS" run "$WORK/a/scenario.yaml" --out "$WORK/c" >/dev/null || fail "run c"
cmp -s "$WORK/a/log.csv" "$WORK/c/log.csv" && pass "scenario.yaml re-runs" || fail "re-run differs"

# 6. An interrupted run leaves nothing that looks complete (and clears an older run's files).
cp -r "$WORK/a" "$WORK/d"
"$IBVS" run --set camera.width=160 --set camera.height=160 --set camera.pixel_size_m=2.45e-5 \
  --set duration_s=600 --out "$WORK/d" >/dev/null &
pid=$!
# Killed once it simulates (its log is open, so the older outputs are gone), however slow the
# machine (a fixed `sleep 2` assumed that the start-up takes less than 2 s).
while kill -0 "$pid" 2>/dev/null && [[ ! -e "$WORK/d/log.partial.csv" ]]; do sleep 0.05; done
[[ -e "$WORK/d/log.partial.csv" ]] || fail "the 600-s run ended before it opened its log"
kill -9 "$pid" 2>/dev/null; wait "$pid" 2>/dev/null
if [[ -e "$WORK/d/metrics.json" || -e "$WORK/d/log.csv" ]]; then fail "interrupted run looks complete"
else pass "interrupted run"; fi

# 7. EMPC controller files: build, run from the file, reject corrupt and mismatched files.
SCEN="$(dirname "$0")/../../../scenarios/thesis/empc.yaml"
out=$("$IBVS" empc build "$SCEN" -o "$WORK/ctrl.empc") || fail "empc build"
grep -q "3825 regions (s1: 15, s2: 15, s3: 17)" <<<"$out" && pass "empc build region counts" || fail "empc build: $out"
"$IBVS" run "$SCEN" "${SMALL[@]}" --set controller.empc.file="$WORK/ctrl.empc" --out "$WORK/e1" >/dev/null \
  && grep -q '"empc_regions": 3825' "$WORK/e1/metrics.json" && pass "run from controller file" || fail "run from file"
head -c 5000 "$WORK/ctrl.empc" > "$WORK/truncated.empc"
expect_error "truncated controller file" "truncated.empc" "$SCEN" "${SMALL[@]}" --set controller.empc.file="$WORK/truncated.empc"
sed '0,/regions/s/regions/regionz/' "$WORK/ctrl.empc" > "$WORK/corrupt.empc"
expect_error "corrupt controller file" "corrupt.empc" "$SCEN" "${SMALL[@]}" --set controller.empc.file="$WORK/corrupt.empc"
expect_error "mismatched controller file" "ctrl.empc" "$SCEN" "${SMALL[@]}" --set controller.empc.file="$WORK/ctrl.empc" --set controller.empc.yaw_gain=2 --set controller.empc.r_diag=[2,2,2]
expect_error "missing controller file" "controller.empc.file" "$SCEN" "${SMALL[@]}" --set controller.empc.file="$WORK/none.empc"
"$IBVS" run "$SCEN" "${SMALL[@]}" --set controller.empc.file="$WORK/cache.empc" --set controller.empc.build_if_missing=true --out "$WORK/e2" >/dev/null \
  && cmp -s "$WORK/cache.empc" "$WORK/ctrl.empc" && pass "controller cache = empc build output" || fail "controller cache"

echo "$failures failure(s)"
[[ $failures -eq 0 ]]
