#!/usr/bin/env bash
# The device check: every correctness result and every figure of the engine on one
# device, from a bundle (benchmarks/device/bundle.sh), in one command. Needs only bash,
# coreutils, python3 and the bundle (plus PyTorch for the official comparison).
#
#   check.sh --bundle DIR --output DIR [--quick] [--device D] [--official SRC]
#
# Steps (each with a time budget; a failing step does not stop the later ones):
#   devices   longstream devices (text and --json: driver, subgroups, f16, cooperative matrices)
#   tests     the op tests (quick), and the runtime and golden model tests, validation layer on
#   verify    longstream verify on the golden files, default kernels, then every other kernel
#             family the device can run and each fusion switched (fuse-qkv, fuse-ln), forced in
#             turn (quick: the default only)
#   bench     longstream-bench --random-weights at each size, mode and dtype, with the per-op
#             breakdown (quick: the first size, stream-causal, f32)
#   coopmat   where the device can run both VK_NV_cooperative_matrix and VK_KHR_cooperative_matrix
#             kernels: verify and one bench (first size, stream-causal, f32) with coopmat=nv and
#             with coopmat=khr, shown side by side (and beside the official code's FPS)
#   official  the official PyTorch code on the same weights, frames and settings
#             (compare_official.py) at fp32, tf32 and bf16, with the FPS ratios (needs --official)
# and then summary.md + summary.json in the output folder.
#
# Options:
#   --quick               devices, op tests, one verify, one bench (fits 3 minutes on an H100)
#   --device D            Vulkan device index or name substring (default: the engine's choice)
#   --official SRC        a checkout of the official repository (github.com/3DAgentWorld/LongStream)
#   --python PY           the Python with PyTorch for --official (default: python3)
#   --config NAME         architecture for the bench and the official side: released (default) or tiny
#   --sizes HxW,...       bench and official input sizes (default: 154x518,392x518; quick: the first)
#   --frames N            frames per bench / official run (default: 16; quick: 8)
#   --keyframe-stride N, --refresh N, --window N   protocol settings of both sides (default: 4, 3, 8)
#   --steps LIST          run only these steps (comma list of the names above, and op-perf: the
#                         GEMM/conv/attention perf mode, not run by default)
#   --test-filter PAT     gtest filter for the test suites (default: all tests)
#   --budget-scale F      multiply every time budget by F (slow devices, e.g. lavapipe in CI)
#   --work DIR            scratch folder for the official side's weight file (4.4 GiB; default: a
#                         temporary folder, removed at the end like everything else that is no result)
#   --cache DIR           pipeline caches ($XDG_CACHE_HOME) to reuse between tries (default: temporary)
set -uo pipefail

usage() {
  sed -n '2,/^set -uo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//' >&2
  exit 2
}

HERE="$(cd "$(dirname "$0")" && pwd)"
BUNDLE="" OUTPUT="" QUICK=0 DEVICE="" OFFICIAL="" PYTHON="python3" CONFIG="released" SIZES="" FRAMES=""
STRIDE=4 REFRESH=3 WINDOW=8 STEPS="" TEST_FILTER="" SCALE=1 WORK="" CACHE=""
while [ $# -gt 0 ]; do
  case "$1" in
    --bundle) BUNDLE="${2:?}"; shift 2 ;;
    --output) OUTPUT="${2:?}"; shift 2 ;;
    --quick) QUICK=1; shift ;;
    --device) DEVICE="${2:?}"; shift 2 ;;
    --official) OFFICIAL="${2:?}"; shift 2 ;;
    --python) PYTHON="${2:?}"; shift 2 ;;
    --config) CONFIG="${2:?}"; shift 2 ;;
    --sizes) SIZES="${2:?}"; shift 2 ;;
    --frames) FRAMES="${2:?}"; shift 2 ;;
    --keyframe-stride) STRIDE="${2:?}"; shift 2 ;;
    --refresh) REFRESH="${2:?}"; shift 2 ;;
    --window) WINDOW="${2:?}"; shift 2 ;;
    --steps) STEPS="${2:?}"; shift 2 ;;
    --test-filter) TEST_FILTER="${2:?}"; shift 2 ;;
    --budget-scale) SCALE="${2:?}"; shift 2 ;;
    --work) WORK="${2:?}"; shift 2 ;;
    --cache) CACHE="${2:?}"; shift 2 ;;
    -h|--help) usage ;;
    *) echo "check.sh: unknown option '$1'" >&2; usage ;;
  esac
done
[ -n "$BUNDLE" ] || { [ -x "$HERE/longstream" ] && BUNDLE="$HERE"; }  # check.sh inside a bundle
[ -n "$BUNDLE" ] && [ -n "$OUTPUT" ] || usage
[ -x "$BUNDLE/longstream" ] || { echo "check.sh: --bundle $BUNDLE: no longstream executable there" >&2; exit 2; }
BUNDLE="$(cd "$BUNDLE" && pwd)"
mkdir -p "$OUTPUT" || exit 2
OUTPUT="$(cd "$OUTPUT" && pwd)"
# Scratch (the unpacked layer, test files, weights, caches) lives outside the output folder,
# which keeps only results, and goes at the end, also when the check is stopped.
SCRATCH="$(mktemp -d "${TMPDIR:-/tmp}/longstream-check.XXXXXX")" || exit 2
trap 'rm -rf "$SCRATCH"' EXIT
trap 'exit 143' TERM INT
[ -n "$WORK" ] || WORK="$SCRATCH/work"
[ -n "$CACHE" ] || CACHE="$SCRATCH/cache"
mkdir -p "$CACHE" && CACHE="$(cd "$CACHE" && pwd)"
case "$SCALE" in ''|*[!0-9.]*) echo "check.sh: --budget-scale must be a number" >&2; exit 2 ;; esac
if [ -z "$STEPS" ]; then
  if [ "$QUICK" = 1 ]; then STEPS="devices,tests,verify,bench"; else STEPS="devices,tests,verify,bench,coopmat,official"; fi
fi
if [ "$QUICK" = 1 ]; then
  : "${SIZES:=154x518}" "${FRAMES:=8}"
  SIZES="${SIZES%%,*}"
else
  : "${SIZES:=154x518,392x518}" "${FRAMES:=16}"
fi
has_step() { case ",$STEPS," in *",$1,"*) return 0 ;; *) return 1 ;; esac; }
mkdir -p "$OUTPUT/logs" "$SCRATCH/tmp"
: > "$OUTPUT/steps.tsv"
T0=$SECONDS

# Time budgets in seconds on an H100 (docs/performance.md, "Device check", says how they were
# estimated); their sum is the wall-time bound: 540 s for the full check, 180 s for --quick.
# The coopmat step's 60 s are an estimate no GPU has checked yet: two verifies and two short benches.
if [ "$QUICK" = 1 ]; then
  B_HOST=10 B_DEVICES=20 B_TESTS=80 B_VERIFY=30 B_BENCH=35 B_COOPMAT=0 B_OFFICIAL=0 B_OPPERF=0 B_SUMMARY=5
else
  B_HOST=10 B_DEVICES=20 B_TESTS=130 B_VERIFY=75 B_BENCH=130 B_COOPMAT=60 B_OFFICIAL=100 B_OPPERF=0 B_SUMMARY=15
fi
[ "$B_COOPMAT" -eq 0 ] && has_step coopmat && B_COOPMAT=60  # asked for with --quick
has_step op-perf && B_OPPERF=60
# verify's bound on every output's max |x - ref| / max|ref|, f16 paths included (they are
# reported, not failed, without one). f16 weights, caches, cooperative-matrix GEMMs and flash
# attention stay under 3.4e-3 on lavapipe (docs/numerics.md); broken fragment primitives give O(1).
VERIFY_MAX_ERROR=1e-2
[ "$B_OFFICIAL" -eq 0 ] && has_step official && B_OFFICIAL=100  # asked for with --quick
scaled() { awk -v b="$1" -v s="$SCALE" 'BEGIN { printf "%d", b * s + 0.5 }'; }

say() { echo "[check $(( SECONDS - T0 ))s] $*"; }
# record NAME STATUS SECONDS BUDGET LOG NOTE
record() { printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$1" "$2" "$3" "$4" "$5" "${6//$'\t'/ }" >> "$OUTPUT/steps.tsv"; }
# run_timed SECONDS LOG CMD...: runs CMD with a time limit, output to LOG; returns its exit code (124: out of time)
run_timed() {
  local limit="$1" log="$2"
  shift 2
  [ "$limit" -ge 1 ] 2>/dev/null || limit=1
  echo "\$ $*" >> "$log"
  timeout --kill-after=5 "$limit" "$@" >> "$log" 2>&1
  local rc=$?
  if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then echo "TIMEOUT: stopped by check.sh after ${limit} s" >> "$log"; fi
  return $rc
}
remaining() { local r=$(( $1 - SECONDS )); [ $r -gt 0 ] && echo $r || echo 0; }
DEVICE_ARGS=()
[ -n "$DEVICE" ] && DEVICE_ARGS=(--device "$DEVICE")

# --- host: driver, Vulkan ICD, glibc, validation layer ------------------------------------
step_start=$SECONDS
HOST_LOG="$OUTPUT/logs/host.log"
HOST_NOTES=()
{
  echo "uname: $(uname -a)"
  echo "glibc: $(getconf GNU_LIBC_VERSION 2>/dev/null || ldd --version 2>/dev/null | head -n1)"
  if command -v nvidia-smi >/dev/null; then
    nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv 2>&1 || true
  fi
} > "$HOST_LOG" 2>&1
glibc_host="$(getconf GNU_LIBC_VERSION 2>/dev/null | awk '{print $2}')"
glibc_needed="$(sed -n 's/.*"glibc_needed": *"\([0-9.]*\)".*/\1/p' "$BUNDLE/MANIFEST.json" 2>/dev/null | sed -n 1p)"
if [ -n "$glibc_host" ] && [ -n "$glibc_needed" ] &&
   [ "$(printf '%s\n%s\n' "$glibc_needed" "$glibc_host" | sort -V | head -n1)" != "$glibc_needed" ]; then
  HOST_NOTES+=("host glibc $glibc_host is older than the $glibc_needed the bundle needs: the executables will not start")
fi
# The Vulkan loader finds ICD manifests in these folders (or VK_DRIVER_FILES / VK_ICD_FILENAMES).
ICD_DIRS=(/usr/share/vulkan/icd.d /etc/vulkan/icd.d /usr/local/share/vulkan/icd.d /usr/local/etc/vulkan/icd.d)
xdg_data="${XDG_DATA_DIRS:-/usr/local/share:/usr/share}" xdg_config="${XDG_CONFIG_DIRS:-/etc/xdg}"
for d in ${xdg_data//:/ } ${xdg_config//:/ }; do
  case " ${ICD_DIRS[*]} " in *" $d/vulkan/icd.d "*) ;; *) ICD_DIRS+=("$d/vulkan/icd.d") ;; esac
done
icds=()
if [ -n "${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-}" ]; then
  IFS=: read -r -a icds <<< "${VK_DRIVER_FILES:-$VK_ICD_FILENAMES}"
  echo "ICD manifests from VK_DRIVER_FILES / VK_ICD_FILENAMES: ${icds[*]}" >> "$HOST_LOG"
else
  for d in "${ICD_DIRS[@]}"; do
    for f in "$d"/*.json; do [ -f "$f" ] && icds+=("$f"); done
  done
  echo "ICD manifests in ${ICD_DIRS[*]}: ${icds[*]:-none}" >> "$HOST_LOG"
fi
if [ ${#icds[@]} -eq 0 ]; then
  # A driver installed without its Vulkan manifest (e.g. a container without the 'graphics'
  # driver capability) may still have the ICD library; point the loader at it.
  nvlib=""
  for lib in libGLX_nvidia.so.0 libEGL_nvidia.so.0; do
    for d in /usr/lib/x86_64-linux-gnu /usr/lib64 /usr/lib /lib/x86_64-linux-gnu /usr/local/nvidia/lib64; do
      [ -e "$d/$lib" ] && { nvlib="$d/$lib"; break 2; }
    done
  done
  if [ -n "$nvlib" ]; then
    mkdir -p "$OUTPUT/icd"
    printf '{"file_format_version": "1.0.0", "ICD": {"library_path": "%s", "api_version": "1.3.0"}}\n' "$nvlib" \
      > "$OUTPUT/icd/nvidia_icd.json"
    export VK_DRIVER_FILES="$OUTPUT/icd/nvidia_icd.json" VK_ICD_FILENAMES="$OUTPUT/icd/nvidia_icd.json"
    HOST_NOTES+=("no Vulkan ICD manifest in ${ICD_DIRS[*]}; wrote $OUTPUT/icd/nvidia_icd.json for $nvlib")
  else
    HOST_NOTES+=("no Vulkan ICD found: no manifest (*.json) in ${ICD_DIRS[*]} and no libGLX_nvidia.so.0 /
libEGL_nvidia.so.0; install the GPU driver's Vulkan part (NVIDIA: nvidia_icd.json + libGLX_nvidia.so.0; in a
container, NVIDIA_DRIVER_CAPABILITIES must include 'graphics'), or set VK_DRIVER_FILES")
  fi
fi
# The validation layer: unpacked from the bundle into the output folder.
VALIDATION=0
LAYER_STATUS="not in the bundle"
if [ -f "$BUNDLE/layer/libVkLayer_khronos_validation.so.gz" ]; then
  LAYER_DIR="$SCRATCH/vulkan-layer"
  mkdir -p "$LAYER_DIR"
  cp "$BUNDLE/layer/VkLayer_khronos_validation.json" "$LAYER_DIR/"
  if command -v gzip >/dev/null; then
    gzip -dc "$BUNDLE/layer/libVkLayer_khronos_validation.so.gz" > "$LAYER_DIR/libVkLayer_khronos_validation.so"
  else
    "$PYTHON" -c 'import gzip, shutil, sys; shutil.copyfileobj(gzip.open(sys.argv[1]), open(sys.argv[2], "wb"))' \
      "$BUNDLE/layer/libVkLayer_khronos_validation.so.gz" "$LAYER_DIR/libVkLayer_khronos_validation.so"
  fi
  export VK_LAYER_PATH="$LAYER_DIR"
  if LONGSTREAM_VALIDATION=1 run_timed "$(scaled 5)" "$OUTPUT/logs/layer_probe.log" "$BUNDLE/longstream" devices "${DEVICE_ARGS[@]}"; then
    VALIDATION=1
    LAYER_STATUS="on (bundled layer)"
  elif run_timed "$(scaled 5)" "$OUTPUT/logs/layer_probe.log" "$BUNDLE/longstream" devices "${DEVICE_ARGS[@]}"; then
    LAYER_STATUS="unusable here (logs/layer_probe.log): the device tests ran without it"
    HOST_NOTES+=("the bundled validation layer does not load here (it needs the host's libstdc++ with GLIBCXX_3.4.30); device tests ran without validation")
  else
    LAYER_STATUS="not probed: longstream devices fails without it too (logs/layer_probe.log)"
  fi
fi
export LONGSTREAM_GOLDEN_DIR="$BUNDLE/golden" LONGSTREAM_TEST_TMP="$SCRATCH/tmp" XDG_CACHE_HOME="$CACHE"
[ -n "$DEVICE" ] && export LONGSTREAM_DEVICE="$DEVICE"
{
  echo "validation layer: $LAYER_STATUS"
  for n in "${HOST_NOTES[@]}"; do echo "note: $n"; done
} >> "$HOST_LOG"
for n in "${HOST_NOTES[@]}"; do say "note: $n"; done
record host "$([ ${#icds[@]} -gt 0 ] || [ -n "${VK_DRIVER_FILES:-}" ] && echo pass || echo fail)" \
  $(( SECONDS - step_start )) "$(scaled $B_HOST)" logs/host.log "validation layer: $LAYER_STATUS${HOST_NOTES:+; ${HOST_NOTES[*]}}"

# --- 1. devices -----------------------------------------------------------------------------
if has_step devices; then
  say "devices"
  step_start=$SECONDS
  deadline=$(( SECONDS + $(scaled $B_DEVICES) ))
  log="$OUTPUT/logs/devices.log"
  status=pass
  run_timed "$(remaining $deadline)" "$log" "$BUNDLE/longstream" devices "${DEVICE_ARGS[@]}" || status=fail
  sed -n '2,$p' "$log" > "$OUTPUT/devices.txt"
  timeout --kill-after=5 "$(remaining $deadline)" "$BUNDLE/longstream" devices --json "${DEVICE_ARGS[@]}" \
    > "$OUTPUT/devices.json" 2>> "$log" || status=fail
  [ "$(remaining $deadline)" -gt 0 ] || status=timeout
  record devices $status $(( SECONDS - step_start )) "$(scaled $B_DEVICES)" logs/devices.log ""
fi

# What the chosen device can run (from devices.json): "KEY=VALUE" per line.
device_field() {
  [ -s "$OUTPUT/devices.json" ] || { "$BUNDLE/longstream" devices --json "${DEVICE_ARGS[@]}" > "$OUTPUT/devices.json" 2>/dev/null; }
  "$PYTHON" - "$OUTPUT/devices.json" "$1" <<'PY' 2>/dev/null
import json, sys
j = json.load(open(sys.argv[1]))
d = next(d for d in j["devices"] if d["index"] == j["selected"])
what = sys.argv[2]
if what == "alternatives":  # every kernel choice the device can run that is not its default
    for key in ("gemm", "attention", "norm", "subgroups", "fuse-qkv", "fuse-ln"):
        for value, state in d["kernel_choices"].get(key, {}).items():
            if state == "ok" and (d["kernels"] or {}).get(key) != value:
                print(f"{key}={value}")
elif what == "f16":
    print((d["kernels"] or {}).get("f16", "off"))
elif what == "coopmat":  # the cooperative-matrix extensions whose kernels the device can run
    for api in ("nv", "khr"):
        if d["kernel_choices"].get("coopmat", {}).get(api) == "ok":
            print(api)
PY
}

# --- 2. tests -------------------------------------------------------------------------------
if has_step tests; then
  step_start=$SECONDS
  deadline=$(( SECONDS + $(scaled $B_TESTS) ))
  mkdir -p "$OUTPUT/tests"
  if [ "$QUICK" = 1 ]; then suites=(op_tests); else suites=(runtime_tests op_tests model_tests); fi
  status=pass
  notes=""
  for i in "${!suites[@]}"; do
    suite="${suites[$i]}"
    left=$(remaining $deadline)
    # The op tests take the largest share; the others what they need (runtime ~1/8, model ~3/8 of the budget).
    case "$suite" in runtime_tests) share=$(( $(scaled $B_TESTS) / 8 )) ;; op_tests) share=$(( left - $(scaled $B_TESTS) * 3 / 8 )) ;; *) share=$left ;; esac
    [ "$QUICK" = 1 ] && share=$left
    [ $share -gt $left ] && share=$left
    [ $share -lt 5 ] && share=$left
    say "tests: $suite (${share}s)"
    log="$OUTPUT/logs/$suite.log"
    filter=()
    [ -n "$TEST_FILTER" ] && filter=(--gtest_filter="$TEST_FILTER")
    LONGSTREAM_VALIDATION=$VALIDATION run_timed "$share" "$log" "$BUNDLE/$suite" --gtest_brief=1 \
      --gtest_output="xml:$OUTPUT/tests/$suite.xml" "${filter[@]}"
    rc=$?
    if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then
      status=timeout; notes+="$suite ran out of time; "
    elif [ $rc -ne 0 ]; then
      [ "$status" = pass ] && status=fail; notes+="$suite failed (exit $rc); "
    fi
  done
  [ "$VALIDATION" = 1 ] || notes+="without the validation layer; "
  record tests $status $(( SECONDS - step_start )) "$(scaled $B_TESTS)" logs/ "${notes%; }"
fi

# --- 3. verify ------------------------------------------------------------------------------
if has_step verify; then
  step_start=$SECONDS
  deadline=$(( SECONDS + $(scaled $B_VERIFY) ))
  mkdir -p "$OUTPUT/verify"
  runs=("default:")
  if [ "$QUICK" != 1 ]; then
    while read -r choice; do [ -n "$choice" ] && runs+=("$choice:--kernels $choice"); done < <(device_field alternatives)
    [ "$(device_field f16)" = on ] && runs+=("f16-weights-kv:--weights-dtype f16 --kv-dtype f16")
  fi
  status=pass
  notes=""
  for i in "${!runs[@]}"; do
    label="${runs[$i]%%:*}"
    read -r -a extra <<< "${runs[$i]#*:}"
    left=$(remaining $deadline)
    if [ "$left" -lt 3 ]; then status=partial; notes+="not run (step budget spent): $label; "; continue; fi
    share=$(( left / (${#runs[@]} - i) ))
    [ $i -eq 0 ] && [ ${#runs[@]} -gt 1 ] && share=$(( share * 2 ))  # the first one also compiles the pipelines
    [ $share -gt $left ] && share=$left
    say "verify: $label (${share}s)"
    log="$OUTPUT/verify/${label//[^A-Za-z0-9_.-]/_}.txt"
    run_timed "$share" "$log" "$BUNDLE/longstream" verify --weights "$BUNDLE/golden/tiny_weights.safetensors" \
      --io "$BUNDLE/golden/tiny_io.safetensors" --max-error "$VERIFY_MAX_ERROR" "${extra[@]}" "${DEVICE_ARGS[@]}"
    rc=$?
    if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then status=timeout; notes+="$label: out of time; "
    elif [ $rc -ne 0 ]; then [ "$status" = pass ] && status=fail; notes+="$label: FAIL; "
    fi
  done
  record verify $status $(( SECONDS - step_start )) "$(scaled $B_VERIFY)" verify/ "${notes%; }"
fi

# --- 4. bench -------------------------------------------------------------------------------
# One longstream-bench per dtype runs every size and mode on weights generated once; it
# rewrites its JSON after every run, so a time-out keeps the finished runs.
SETTINGS=(--keyframe-stride "$STRIDE" --refresh "$REFRESH" --window "$WINDOW")
if has_step bench; then
  step_start=$SECONDS
  deadline=$(( SECONDS + $(scaled $B_BENCH) ))
  mkdir -p "$OUTPUT/bench"
  IFS=, read -r -a sizes <<< "$SIZES"
  if [ "$QUICK" = 1 ]; then modes="stream-causal"; dtypes=(f32)
  else
    modes="stream-causal,stream-window,batch"; dtypes=(f32)
    [ "$(device_field f16)" = on ] && dtypes+=(f16)
  fi
  IFS=, read -r -a mode_list <<< "$modes"
  runs_per_process=$(( ${#sizes[@]} * ${#mode_list[@]} ))
  status=pass notes=""
  for i in "${!dtypes[@]}"; do
    dtype="${dtypes[$i]}"
    left=$(remaining $deadline)
    if [ "$left" -lt 10 ]; then status=partial; notes+="not run (step budget spent): $dtype; "; continue; fi
    share=$(( left / (${#dtypes[@]} - i) ))
    # Each run streams for at most a quarter of its part of the share; the weights (once), the
    # set-up and the profiled frames of each run take the rest.
    limit=$(awk -v s="$share" -v n="$runs_per_process" 'BEGIN { l = (s - 10) / n / 4; printf "%.1f", (l < 1 ? 1 : l) }')
    say "bench: $dtype, $SIZES, $modes (${share}s, each run streams <= ${limit}s)"
    dt=()
    [ "$dtype" = f16 ] && dt=(--weights-dtype f16 --kv-dtype f16)
    run_timed "$share" "$OUTPUT/bench/$dtype.log" "$BUNDLE/longstream-bench" --random-weights --config "$CONFIG" \
      --input-size "$SIZES" --frames "$FRAMES" --mode "$modes" "${SETTINGS[@]}" "${dt[@]}" --profile-frames 2 \
      --time-limit "$limit" --json "$OUTPUT/bench/$dtype.json" --csv "$OUTPUT/bench/$dtype.csv" --quiet \
      "${DEVICE_ARGS[@]}"
    rc=$?
    done_runs=$("$PYTHON" -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["runs"]))' \
      "$OUTPUT/bench/$dtype.json" 2>/dev/null || echo 0)
    if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then status=timeout; notes+="$dtype: out of time after $done_runs of $runs_per_process runs; "
    elif [ $rc -ne 0 ]; then [ "$status" = pass ] && status=fail; notes+="$dtype: exit $rc (bench/$dtype.log); "
    fi
  done
  record bench $status $(( SECONDS - step_start )) "$(scaled $B_BENCH)" bench/ "${notes%; }"
fi

# --- 4b. coopmat: the same checks on each cooperative-matrix extension ---------------------
# Verify and one bench per extension (coopmat=nv, coopmat=khr), so that the NVIDIA driver's
# two paths to the same tensor cores are compared with figures; where the device has only
# one, that one alone (its default runs already measured it) and the note says so.
if has_step coopmat; then
  step_start=$SECONDS
  deadline=$(( SECONDS + $(scaled $B_COOPMAT) ))
  mkdir -p "$OUTPUT/coopmat" "$OUTPUT/verify"
  mapfile -t apis < <(device_field coopmat)
  status=pass notes=""
  if [ ${#apis[@]} -eq 0 ]; then
    status=skipped notes="no cooperative-matrix extension usable here (devices.json: cooperative_matrix.apis)"
  else
    [ ${#apis[@]} -eq 1 ] && notes="only coopmat=${apis[0]} usable here; "
    for i in "${!apis[@]}"; do
      api="${apis[$i]}"
      left=$(remaining $deadline)
      if [ "$left" -lt 5 ]; then status=partial; notes+="not run (step budget spent): $api; "; continue; fi
      share=$(( left / (${#apis[@]} - i) ))
      say "coopmat: $api (${share}s)"
      run_timed "$(( share / 3 ))" "$OUTPUT/verify/coopmat_$api.txt" "$BUNDLE/longstream" verify \
        --weights "$BUNDLE/golden/tiny_weights.safetensors" --io "$BUNDLE/golden/tiny_io.safetensors" \
        --max-error "$VERIFY_MAX_ERROR" --kernels "coopmat=$api" "${DEVICE_ARGS[@]}"
      rc=$?
      if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then status=timeout; notes+="verify $api: out of time; "
      elif [ $rc -ne 0 ]; then [ "$status" = pass ] && status=fail; notes+="verify $api: FAIL; "
      fi
      left=$(remaining $deadline)
      limit=$(awk -v s="$left" -v n="$(( ${#apis[@]} - i ))" 'BEGIN { l = (s / n - 10) / 4; printf "%.1f", (l < 1 ? 1 : l) }')
      run_timed "$(( left / (${#apis[@]} - i) ))" "$OUTPUT/coopmat/$api.log" "$BUNDLE/longstream-bench" --random-weights \
        --config "$CONFIG" --input-size "${SIZES%%,*}" --frames "$FRAMES" --mode stream-causal "${SETTINGS[@]}" \
        --kernels "coopmat=$api" --profile-frames 2 --time-limit "$limit" --json "$OUTPUT/coopmat/$api.json" \
        --csv "$OUTPUT/coopmat/$api.csv" --quiet "${DEVICE_ARGS[@]}"
      rc=$?
      if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then status=timeout; notes+="bench $api: out of time; "
      elif [ $rc -ne 0 ]; then [ "$status" = pass ] && status=fail; notes+="bench $api: exit $rc (coopmat/$api.log); "
      fi
    done
  fi
  record coopmat $status $(( SECONDS - step_start )) "$(scaled $B_COOPMAT)" coopmat/ "${notes%; }"
fi

# --- 5. official ----------------------------------------------------------------------------
if has_step official; then
  step_start=$SECONDS
  deadline=$(( SECONDS + $(scaled $B_OFFICIAL) ))
  mkdir -p "$OUTPUT/official"
  log="$OUTPUT/logs/official.log"
  if [ -z "$OFFICIAL" ]; then
    record official skipped 0 "$(scaled $B_OFFICIAL)" "" "no --official checkout given"
  elif ! "$PYTHON" -c "import torch, numpy" >> "$log" 2>&1; then
    record official fail $(( SECONDS - step_start )) "$(scaled $B_OFFICIAL)" logs/official.log \
      "$PYTHON cannot import torch and numpy (--python PY)"
  else
    say "official: weights"
    mkdir -p "$WORK"
    weights="$WORK/weights_${CONFIG//[^A-Za-z0-9_.-]/_}.safetensors"
    status=pass notes=""
    # Weights: generated here (the released size cannot travel), written once, read by both sides.
    if ! run_timed "$(remaining $deadline)" "$log" "$BUNDLE/longstream" convert --random-weights --config "$CONFIG" \
         --output "$weights" --force; then
      status=fail; notes="writing the random weights failed"
    else
      IFS=, read -r -a sizes <<< "$SIZES"
      runs=$(( ${#sizes[@]} * 3 * 3 ))
      left=$(remaining $deadline)
      # ~30 s of the budget go to loading the model and the agreement checks; the rest is shared by the runs.
      limit=$(awk -v l="$left" -v n="$runs" 'BEGIN { t = (l - 30) / n / 1.5; printf "%.1f", (t < 1 ? 1 : t) }')
      say "official: compare_official.py (${left}s, each run <= ${limit}s)"
      engine_args=""
      [ -n "$DEVICE" ] && engine_args="--device $DEVICE"
      results=()
      for f in "$OUTPUT"/bench/*.json; do [ -f "$f" ] && results+=("$f"); done
      run_timed "$left" "$log" "$PYTHON" "$BUNDLE/compare_official.py" --official "$OFFICIAL" --weights "$weights" \
        --input-size "$SIZES" --mode stream-causal,stream-window,batch --precision fp32,tf32,bf16 \
        --frames "$FRAMES" "${SETTINGS[@]}" --time-limit "$limit" --check first --cli "$BUNDLE/longstream" \
        --engine-args "$engine_args" --json "$OUTPUT/official/compare.json" \
        ${results[@]:+--engine-results "${results[@]}"}
      rc=$?
      if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then status=timeout; notes="out of time"
      elif [ $rc -ne 0 ]; then status=fail; notes="compare_official.py exit $rc"
      fi
    fi
    rm -f "$weights"  # 4.4 GiB for the released size
    record official $status $(( SECONDS - step_start )) "$(scaled $B_OFFICIAL)" logs/official.log "$notes"
  fi
fi

# --- optional: op perf mode -----------------------------------------------------------------
if has_step op-perf; then
  step_start=$SECONDS
  say "op-perf"
  status=pass
  run_timed "$(scaled $B_OPPERF)" "$OUTPUT/logs/op_perf.log" "$BUNDLE/longstream-op-perf" --op all "${DEVICE_ARGS[@]}" ||
    status=$([ $? -eq 124 ] && echo timeout || echo fail)
  record op-perf $status $(( SECONDS - step_start )) "$(scaled $B_OPPERF)" logs/op_perf.log ""
fi

# --- 6. summary -----------------------------------------------------------------------------
printf '%s\n' "quick=$QUICK" "device=$DEVICE" "config=$CONFIG" "sizes=$SIZES" "frames=$FRAMES" \
  "settings=keyframe_stride $STRIDE, refresh $REFRESH, window $WINDOW" "budget_scale=$SCALE" \
  "validation=$LAYER_STATUS" "official=$OFFICIAL" "wall_s=$(( SECONDS - T0 ))" \
  "budget_s=$(( $(scaled $B_HOST) + $(scaled $B_DEVICES) + $(scaled $B_TESTS) + $(scaled $B_VERIFY) + $(scaled $B_BENCH) + \
     $(scaled $B_COOPMAT) + $(scaled $B_OFFICIAL) + $(scaled $B_OPPERF) + $(scaled $B_SUMMARY) ))" > "$OUTPUT/check.env"
say "summary"
if ! timeout 60 "$PYTHON" "$BUNDLE/summarize.py" "$OUTPUT" > "$OUTPUT/logs/summary.log" 2>&1 &&
   ! timeout 60 python3 "$BUNDLE/summarize.py" "$OUTPUT" >> "$OUTPUT/logs/summary.log" 2>&1; then
  { echo "# Device check (summary.py failed: logs/summary.log)"; echo; echo '| step | status | s | budget s | log | note |'
    echo '|---|---|---|---|---|---|'; sed 's/\t/ | /g; s/^/| /; s/$/ |/' "$OUTPUT/steps.tsv"; } > "$OUTPUT/summary.md"
fi
cat "$OUTPUT/summary.md" 2>/dev/null | sed -n '1,60p'
say "done: $OUTPUT/summary.md, $OUTPUT/summary.json"
! cut -f2 "$OUTPUT/steps.tsv" | grep -vE '^(pass|skipped)$' > /dev/null
