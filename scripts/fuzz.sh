#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/) with clang into build-fuzz/ and runs each one for
# SECONDS (default 60) on a scratch copy of its committed seed corpus (tests/fuzz/corpus/).
# Exits 1 if a fuzzer finds a crash, a sanitizer report, a timeout, a leak or an RSS blow-up;
# the reproducer's path is printed (re-run it: build-fuzz/tests/fuzz/<fuzzer> <file>).
#
#   scripts/fuzz.sh            # 60 s per fuzzer
#   scripts/fuzz.sh 600        # 10 min per fuzzer
#   FUZZ_JOBS=2 scripts/fuzz.sh   # build parallelism (default 2)
#
# Environment: FUZZ_BUILD_DIR (default build-fuzz), FUZZ_OUT_DIR (default $FUZZ_BUILD_DIR/runs:
# logs, grown corpora and artifacts of this run), FUZZERS (default "mesh_upload_fuzzer
# request_fuzzer obj_reader_fuzzer ply_reader_fuzzer stl_reader_fuzzer off_reader_fuzzer"),
# FUZZ_SEED (libFuzzer's -seed; default: a random one).
#
# CI runs `FUZZ_SEED=1 scripts/fuzz.sh 60`: with a fixed seed the same binary explores the same
# inputs in the same order, so a CI failure reproduces exactly and the gate does not fail at
# random on unchanged code. Exploration with fresh seeds (and -fork) is development work; what
# it finds becomes a seed in tests/fuzz/corpus/ (tests/fuzz/README.md).
set -euo pipefail

seconds="${1:-60}"
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${FUZZ_BUILD_DIR:-$root/build-fuzz}"
out="${FUZZ_OUT_DIR:-$build/runs}"
jobs="${FUZZ_JOBS:-2}"
fuzzers=(${FUZZERS:-mesh_upload_fuzzer request_fuzzer obj_reader_fuzzer ply_reader_fuzzer
  stl_reader_fuzzer off_reader_fuzzer})

command -v clang++ >/dev/null || { echo "fuzz: clang++ not found (scripts/bootstrap.sh installs it)" >&2; exit 2; }

source "$root/scripts/compiler-cache.sh"
if [[ ! -f "$build/build.ninja" ]]; then
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DGRASPD_FUZZ=ON -DGRASPD_BUILD_TESTS=OFF -DGRASPD_BUILD_BENCHMARKS=OFF >/dev/null
fi
ninja -C "$build" -j "$jobs" "${fuzzers[@]}"

# Per fuzzer: the largest input worth mutating, and how long / how much memory one input may
# take before it counts as a hang / a blow-up.
declare -A max_len=([mesh_upload_fuzzer]=16384 [request_fuzzer]=4096 [obj_reader_fuzzer]=16384
  [ply_reader_fuzzer]=16384 [stl_reader_fuzzer]=16384 [off_reader_fuzzer]=16384)
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

# Runs one fuzzer on a scratch copy of its seeds; its exit status goes to $out/<fuzzer>/rc.
run_fuzzer() {
  local fuzzer="$1" corpus="$out/$1/corpus" artifacts="$out/$1/artifacts/"
  rm -rf "${out:?}/$fuzzer"
  mkdir -p "$corpus" "$artifacts"
  cp "$root/tests/fuzz/corpus/$fuzzer/"* "$corpus/"
  echo "fuzz: $fuzzer for ${seconds}s (log $out/$fuzzer/fuzz.log)"
  local rc=0
  "$build/tests/fuzz/$fuzzer" "$corpus" -max_total_time="$seconds" \
    -max_len="${max_len[$fuzzer]:-4096}" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
    -print_final_stats=1 -seed="${FUZZ_SEED:-0}" -artifact_prefix="$artifacts" \
    >"$out/$fuzzer/fuzz.log" 2>&1 || rc=$?
  echo "$rc" >"$out/$fuzzer/rc"
}

# As many fuzzers at once as FUZZ_PARALLEL (default: the cores); each is single-threaded, and
# with a fixed FUZZ_SEED each explores what it would alone, only the wall time shrinks.
parallel="${FUZZ_PARALLEL:-$(nproc)}"
running=0
for fuzzer in "${fuzzers[@]}"; do
  if ((running >= parallel)); then
    wait -n || true  # a failed run is reported below, from its rc file
    running=$((running - 1))
  fi
  run_fuzzer "$fuzzer" &
  running=$((running + 1))
done
wait

failed=0
for fuzzer in "${fuzzers[@]}"; do
  artifacts="$out/$fuzzer/artifacts/"
  log="$out/$fuzzer/fuzz.log"
  rc="$(cat "$out/$fuzzer/rc" 2>/dev/null || echo "no exit status")"
  echo "fuzz: $fuzzer: $(grep -E "^#[0-9]+.*(DONE|pulse|INITED)" "$log" | tail -n 1 || true)"
  if [[ "$rc" != 0 ]] || compgen -G "$artifacts*" >/dev/null; then
    failed=1
    echo "fuzz: $fuzzer FAILED (exit $rc); reproducers:" >&2
    ls -1 "$artifacts" | sed "s|^|  $artifacts|" >&2
    grep -E "ERROR|SUMMARY|invariant broken|runtime error" "$log" | head -n 20 >&2 || true
    # The stack, and each reproducer as base64: a CI run's build directory is gone afterwards.
    grep -E "^ +#[0-9]+ " "$log" | head -n 30 >&2 || true
    for artifact in "$artifacts"*; do
      [[ -f "$artifact" ]] || continue
      echo "fuzz: $(basename "$artifact") as base64 (base64 -d > file; then $fuzzer file):" >&2
      head -c 16384 "$artifact" | base64 -w 0 >&2
      echo >&2
    done
  fi
done
exit "$failed"
