#!/bin/sh
# Builds the libFuzzer harnesses (tests/fuzz/harness) with clang-14 + ASan + UBSan into
# build-fuzz/ and runs each one after the other, one process each (one fuzzer at a time: the
# machine is shared).
#
#   scripts/fuzz.sh [SECONDS] [HARNESS...]    default: 45 CPU seconds each, all harnesses
#
# SECONDS is CPU time of the fuzzer process (on a loaded machine wall time says little): a watcher
# interrupts libFuzzer once the process has used that much (libFuzzer then prints its final
# stats); a wall-clock limit of 20x SECONDS is only a safety net.
# Harnesses: gltf mesh_text point_cache stream container c_api cli. The corpus of each grows in
# build-fuzz/corpus/<harness> (kept between runs); it starts from the generated seeds
# (scripts/fuzz-seeds.py) and the committed regression inputs (tests/fuzz/regressions/<harness>).
# A finding (crash, leak, sanitizer report, timeout, OOM) is written to
# build-fuzz/findings/<harness>/ and makes the script fail; add it to tests/fuzz/regressions/
# once fixed. Prints one line per harness: executions, coverage (cov: edges, ft: features).
# Environment: STRATA_FUZZ_BUILD_DIR (build-fuzz), STRATA_FUZZ_FLAGS (extra libFuzzer flags).
set -eu
cd "$(dirname "$0")/.."
./scripts/setup.sh  # clang-14, libclang-rt-14-dev, gltfpack (seeds); quick when already installed
SECONDS_EACH="${1:-45}"
[ $# -gt 0 ] && shift
HARNESSES="${*:-gltf mesh_text point_cache stream container c_api cli}"
B="${STRATA_FUZZ_BUILD_DIR:-build-fuzz}"
CC_FUZZ="${STRATA_FUZZ_CC:-clang-14}"
CXX_FUZZ="${STRATA_FUZZ_CXX:-clang++-14}"

if [ ! -f "$B/CMakeCache.txt" ]; then
  # Only the harnesses and the CLI (for seeds): no tests, benchmarks or WebAssembly here.
  cmake -S . -B "$B" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER="$CC_FUZZ" -DCMAKE_CXX_COMPILER="$CXX_FUZZ" \
    -DSTRATA_FUZZ=ON -DSTRATA_TESTS=OFF -DSTRATA_BENCH=OFF -DSTRATA_EMCC=STRATA_EMCC-NOTFOUND >/dev/null
fi
cmake --build "$B" -j"$(nproc)" --target fuzz_all
python3 scripts/fuzz-seeds.py "$B" "$B/seeds" >/dev/null

# Leaks and every UBSan finding are fatal; a single allocation above 512 MiB is a finding (the
# entry points cap the decoders at 256 MiB, so only an unchecked size gets there).
export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0:abort_on_error=1:symbolize=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
status=0
for h in $HARNESSES; do
  dict=""
  case "$h" in
    gltf|container|c_api|cli) dict="-dict=tests/fuzz/harness/gltf.dict" ;;
    mesh_text) dict="-dict=tests/fuzz/harness/mesh_text.dict" ;;
  esac
  mkdir -p "$B/corpus/$h" "$B/findings/$h" "$B/logs"
  regressions=""
  [ -d "tests/fuzz/regressions/$h" ] && regressions="tests/fuzz/regressions/$h"
  log="$B/logs/$h.log"
  findings_before=$(ls "$B/findings/$h" | wc -l)
  # shellcheck disable=SC2086
  "$B/fuzz/fuzz_$h" -max_total_time=$((SECONDS_EACH * 20)) -timeout=20 -rss_limit_mb=2560 -malloc_limit_mb=512 \
    -max_len=65536 -print_final_stats=1 $dict -artifact_prefix="$B/findings/$h/" \
    ${STRATA_FUZZ_FLAGS:-} "$B/corpus/$h" "$B/seeds/$h" $regressions >"$log" 2>&1 &
  pid=$!
  # CPU time of the fuzzer (user + system, in clock ticks: /proc/PID/stat fields 14 and 15) and
  # of its finished children (16 and 17: the jobs of STRATA_FUZZ_FLAGS="-fork=1 -ignore_crashes=1",
  # which keeps fuzzing past a finding).
  ticks=$(getconf CLK_TCK)
  cpu=0
  while kill -0 "$pid" 2>/dev/null; do
    cpu=$(awk '{print int(($14 + $15 + $16 + $17) / '"$ticks"')}' "/proc/$pid/stat" 2>/dev/null || echo "$cpu")
    if [ "$cpu" -ge "$SECONDS_EACH" ]; then
      kill -INT "$pid" 2>/dev/null || true
      # With -fork the parent sits in system(), which ignores SIGINT: SIGTERM after a grace period.
      for _ in 1 2 3 4 5 6 7 8 9 10; do kill -0 "$pid" 2>/dev/null && sleep 1; done
      kill -TERM "$pid" 2>/dev/null || true
      break
    fi
    sleep 1
  done
  rc=0
  wait "$pid" || rc=$?
  # 0: wall-clock limit reached; 72: interrupted by the watcher (libFuzzer's interrupt exit code).
  # With -ignore_crashes a finding only shows as a new file in the findings folder.
  if { [ "$rc" -eq 0 ] || [ "$rc" -eq 72 ]; } && [ "$(ls "$B/findings/$h" | wc -l)" -eq "$findings_before" ]; then
    result="ok"
  else
    result="FINDING (exit $rc; see $log and $B/findings/$h/)"
    status=1
  fi
  # -fork: the parent's progress lines count its jobs' executions (its own final stats say 0).
  execs=$(grep -o '^#[0-9]*: cov' "$log" | tail -1 | grep -o '[0-9]*' || true)
  [ -n "$execs" ] || execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)
  cov=$(grep -o 'cov: [0-9]* ft: [0-9]*' "$log" | tail -1 || true)
  echo "fuzz $h: ${execs:-?} executions in ${cpu} CPU s, $cov, $result"
done
exit $status
