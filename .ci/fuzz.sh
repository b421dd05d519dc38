#!/usr/bin/env bash
# CI fuzz stage (called by .ci/run; also runs on its own from any checkout with clang
# and libclang-rt-14-dev): builds the libFuzzer targets with the CMake preset "fuzz",
# replays the committed seeds and regression inputs, then fuzzes every target for a
# fixed time from a fresh temporary corpus seeded with tests/fuzz/seeds/<target>/.
# Fails on any crash, leak, timeout, out-of-memory or sanitizer report and prints the
# reproducer (base64 of the input, and the command that replays it).
#   .ci/fuzz.sh [seconds per target]     (default: $LONGSTREAM_FUZZ_SECONDS or 35)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-${LONGSTREAM_FUZZ_SECONDS:-35}}"
stage_start=$(date +%s)

work="$(mktemp -d /tmp/longstream-fuzz.XXXXXX)"
trap 'rm -rf "$work"' EXIT

echo "== fuzz: configure and build (preset fuzz)"
if ! cmake --preset fuzz >"$work/configure.log" 2>&1; then cat "$work/configure.log"; exit 1; fi
if ! cmake --build --preset fuzz -j2 >"$work/build.log" 2>&1; then cat "$work/build.log"; exit 1; fi
build_end=$(date +%s)
echo "fuzz build: $((build_end - stage_start)) s"

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:symbolize=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
if [ -z "${ASAN_SYMBOLIZER_PATH:-}" ] && [ -x /usr/lib/llvm-14/bin/llvm-symbolizer ]; then
  export ASAN_SYMBOLIZER_PATH=/usr/lib/llvm-14/bin/llvm-symbolizer
fi

# Reproducers survive the run here (an ignored path of the checkout).
keep="build-fuzz/fuzz-artifacts"
rm -rf "$keep"
failed=0
golden="../shared/golden"

# Prints what a failed run left behind: the log's tail and every artifact as base64.
report_failure() {
  local name="$1" log="$2" artifacts="$3"
  echo "FAIL fuzz $name -- last lines of the log:"
  tail -n 60 "$log" | sed 's/^/  | /'
  mkdir -p "$keep/$name"
  local found=0 a
  for a in "$artifacts"/*; do
    [ -f "$a" ] || continue
    found=1
    cp "$a" "$keep/$name/"
    echo "reproducer: $keep/$name/$(basename "$a") ($(stat -c %s "$a") bytes); replay with"
    echo "  build-fuzz/tests/fuzz/${name}_fuzzer $keep/$name/$(basename "$a")"
    echo "  base64 of the input (decode with: base64 -d > input):"
    base64 -w 76 "$a" | head -n 200 | sed 's/^/    /'
  done
  [ "$found" = 1 ] || echo "(no reproducer file was written; the log above names the input)"
  echo "Once fixed, add the input to tests/fuzz/regressions/$name/ (replayed by host_tests)."
}

# A log with a sanitizer report or libFuzzer's crash/leak/timeout/OOM banner.
log_has_report() {
  grep -qE 'runtime error:|ERROR: (AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer|libFuzzer)|SUMMARY: |==[0-9]+== ?ERROR' "$1"
}

for fuzzer in build-fuzz/tests/fuzz/*_fuzzer; do
  [ -x "$fuzzer" ] || continue
  name="$(basename "$fuzzer")"
  name="${name%_fuzzer}"
  dir="$work/$name"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  cp tests/fuzz/seeds/"$name"/* "$dir/corpus/"
  inputs=("$dir/corpus")
  # Inputs that once crashed a target are read as extra corpus (never written to).
  if compgen -G "tests/fuzz/regressions/$name/*" >/dev/null; then inputs+=("tests/fuzz/regressions/$name"); fi
  # The golden model config is a realistic seed (copied into the temporary corpus only).
  if [ "$name" = model_config ] && [ -f "$golden/checkpoints/tiny_config.json" ]; then
    cp "$golden/checkpoints/tiny_config.json" "$dir/corpus/golden_tiny_config.json"
  fi

  # The golden checkpoints (16 MB each, too large to mutate) are replayed once each.
  if [ "$name" = torch_checkpoint ] && compgen -G "$golden/checkpoints/*.pt" >/dev/null; then
    if ! "$fuzzer" -artifact_prefix="$dir/artifacts/" "$golden"/checkpoints/*.pt >"$dir/golden.log" 2>&1 ||
       log_has_report "$dir/golden.log"; then
      report_failure "$name" "$dir/golden.log" "$dir/artifacts"
      failed=1
      continue
    fi
    echo "replayed $(ls "$golden"/checkpoints/*.pt | wc -l) golden checkpoints through ${name}_fuzzer: ok"
  fi

  log="$dir/fuzz.log"
  rc=0
  "$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$dir/artifacts/" "${inputs[@]}" >"$log" 2>&1 || rc=$?
  done_line="$(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -n 1 || true)"
  execs="$(sed -nE 's/^stat::number_of_executed_units:[[:space:]]*([0-9]+).*/\1/p' "$log" | tail -n 1)"
  cov="$(sed -nE 's/.* cov: ([0-9]+) .*/\1/p' <<<"$done_line")"
  ft="$(sed -nE 's/.* ft: ([0-9]+) .*/\1/p' <<<"$done_line")"
  corp="$(sed -nE 's/.* corp: ([0-9]+)\/.*/\1/p' <<<"$done_line")"
  if [ "$rc" -ne 0 ] || [ -z "$done_line" ] || compgen -G "$dir/artifacts/*" >/dev/null || log_has_report "$log"; then
    echo "fuzz $name: FAILED (exit $rc) after ${execs:-?} executions"
    report_failure "$name" "$log" "$dir/artifacts"
    failed=1
  else
    echo "fuzz $name: ok, ${execs} executions in ${seconds} s, cov ${cov}, ft ${ft}, corpus ${corp} inputs"
  fi
done

echo "fuzz stage: $(($(date +%s) - stage_start)) s (build $((build_end - stage_start)) s, ${seconds} s per target)"
exit "$failed"
