#!/usr/bin/env bash
# ctest DeviceBundle.*: packs the bundle from this OpenCV-free build, checks its size and
# that its executables find every library in it (only the bundle's lib folder on the
# library path), runs `longstream devices` and the quick device check on lavapipe from
# it, and checks the summary.
#   bundle_test.sh SOURCE_DIR BUILD_DIR GOLDEN_DIR
set -euo pipefail
SOURCE="$1" BUILD="$2" GOLDEN="$3"
WORK="$BUILD/test_tmp/device_bundle"
BUNDLE="$WORK/bundle"
fail() {
  echo "FAIL: $*" >&2
  exit 1
}
rm -rf "$WORK"
mkdir -p "$WORK"

echo "== bundle.sh"
bash "$SOURCE/benchmarks/device/bundle.sh" --build "$BUILD" --output "$BUNDLE" --golden "$GOLDEN"

echo "== size"
bytes=$(du -sb "$BUNDLE" | cut -f1)
echo "bundle: $bytes bytes ($(( bytes / 1048576 )) MiB)"
[ "$bytes" -le $(( 56 * 1048576 )) ] || fail "the bundle is $bytes bytes, over 56 MiB"

echo "== ldd with only the bundle's lib folder on the library path"
for exe in longstream longstream-bench longstream-op-perf runtime_tests op_tests model_tests; do
  [ -x "$BUNDLE/$exe" ] || fail "$exe is not in the bundle"
  out="$(LD_LIBRARY_PATH="$BUNDLE/lib" ldd "$BUNDLE/$exe")"
  if grep -q "not found" <<< "$out"; then fail "$exe: $(grep 'not found' <<< "$out")"; fi
  if grep -qi opencv <<< "$out"; then fail "$exe links OpenCV"; fi
  grep -q "libvulkan.so.1 => $BUNDLE/lib/libvulkan.so.1" <<< "$out" || fail "$exe does not take the loader from the bundle: $out"
  if grep -q "libstdc++" <<< "$out"; then fail "$exe links libstdc++ dynamically (LONGSTREAM_STATIC_LIBSTDCXX)"; fi
  grep -q 'R.*PATH.*\[\$ORIGIN/lib\]' <<< "$(readelf -d "$BUNDLE/$exe")" || fail "$exe has no \$ORIGIN/lib run path"
done
# Built on Debian 12 (glibc 2.36), the bundle must still start on glibc 2.34 (e.g. Ubuntu 22.04 has 2.35).
python3 - "$BUNDLE/MANIFEST.json" <<'PY' || fail "MANIFEST.json"
import json, sys
m = json.load(open(sys.argv[1]))
assert m["total_bytes"] > 0, m
assert tuple(int(x) for x in m["glibc_needed"].split(".")) <= (2, 34), "needs glibc " + m["glibc_needed"]
PY

echo "== longstream from the bundle"
export LD_LIBRARY_PATH="$BUNDLE/lib"
"$BUNDLE/longstream" devices --device llvmpipe > "$WORK/devices.txt" || fail "longstream devices"
grep -q llvmpipe "$WORK/devices.txt" || fail "longstream devices does not list lavapipe"
grep -q "run .*not in this build" <<< "$("$BUNDLE/longstream" --help)" || fail "--help does not say that run is absent"
set +e
"$BUNDLE/longstream" run --input x --output y 2> "$WORK/run.err"
rc=$?
set -e
[ $rc -eq 2 ] && grep -q "no image support" "$WORK/run.err" || fail "longstream run in this build: exit $rc, $(cat "$WORK/run.err")"
"$BUNDLE/longstream-bench" --random-weights --config tiny --frames 1 --plot x.png 2> "$WORK/plot.err" && fail "--plot accepted"
grep -q "no image support" "$WORK/plot.err" || fail "--plot error: $(cat "$WORK/plot.err")"

echo "== check.sh --device llvmpipe --quick"
# Small settings for lavapipe on a shared CI machine: the tiny architecture, a subset of the
# op tests (the check's machinery is under test here; ctest runs every op test), budgets x6
# (a loaded machine made verify ~8x slower than idle; x6 keeps the whole check under the
# ctest timeout of 1200 s).
set +e
bash "$BUNDLE/check.sh" --bundle "$BUNDLE" --output "$WORK/check" --device llvmpipe --quick --config tiny \
  --sizes 56x70 --frames 4 --budget-scale 6 \
  --test-filter 'Shapes/ElementwiseTest.*:Shapes/LayerNormTest.*:Shapes/UpsampleTest.*' 2>&1 | tee "$WORK/check.log"
rc=${PIPESTATUS[0]}
set -e
[ -f "$WORK/check/summary.md" ] || fail "no summary.md"
[ -f "$WORK/check/summary.json" ] || fail "no summary.json"
python3 - "$WORK/check/summary.json" <<'PY' || fail "summary.json: see above"
import json, sys
s = json.load(open(sys.argv[1]))
status = {x["step"]: x["status"] for x in s["steps"]}
for step in ("host", "devices", "tests", "verify", "bench"):
    assert status.get(step) == "pass", f"step {step}: {status.get(step)} ({s['steps']})"
assert "official" not in status, status
assert s["passed"] is True
assert "llvmpipe" in s["device"]["name"] and s["device"]["type"] == "CPU", s["device"]
assert s["check"]["validation"].startswith("on"), s["check"]["validation"]
suites = {t["suite"]: t for t in s["tests"]}
assert suites["op_tests"]["tests"] > 0 and suites["op_tests"]["failures"] == 0, suites
assert [v["result"] for v in s["verify"]] == ["PASS"], s["verify"]
assert len(s["bench"]) == 1 and s["bench"][0]["fps"] > 0 and s["bench"][0]["mode"] == "stream-causal", s["bench"]
assert s["bench"][0]["top_ops"], "no per-op breakdown"
print("summary.json: ok (wall %s s)" % s["check"]["wall_s"])
PY
[ "$rc" -eq 0 ] || fail "check.sh exited with $rc"
echo "PASS"
