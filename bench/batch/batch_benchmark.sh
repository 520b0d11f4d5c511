#!/usr/bin/env bash
# Plans per second through `graspctl batch` against a graspd that already holds the hierarchy,
# side by side with the same plans run by `graspctl batch` in one process on as many worker
# threads as the server has workers. Prints every run and the medians (bench/README.md, "Batch").
#
#   bench/batch/batch_benchmark.sh [--mesh PATH] [--plans N] [--workers W] [--rounds R]
#                                  [--r R] [--build DIR]
# Defaults: tests/data/meshes/stanford-bunny.obj, 200 plans (seeds 1..N, one run each), 2
# workers, 5 rounds, r = 0.133, build/. The rounds alternate server / in-process so that load
# from elsewhere on the machine hits both alike.
#
# What is compared: the wall time of the whole graspctl process (start, results scan, every
# plan, every row written, the summary). The server run is the second batch on the server (the
# first, a warm-up, built the hierarchy); the in-process run builds the hierarchy once itself
# (its workers wait for that single build), so its plans/s are given as measured and without
# that build time (its row's result.mesh.build_seconds), which is the figure to compare.
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
mesh=$root/tests/data/meshes/stanford-bunny.obj
plans=200 workers=2 rounds=5 reach=0.133 build=$root/build
while [ $# -gt 0 ]; do
  case $1 in
    --mesh) mesh=$2; shift 2 ;;
    --plans) plans=$2; shift 2 ;;
    --workers) workers=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --r) reach=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    *) echo "batch_benchmark: unknown argument $1" >&2; exit 2 ;;
  esac
done
graspctl=$build/client/graspctl
graspd=$build/server/graspd
[ -x "$graspctl" ] && [ -x "$graspd" ] || { echo "batch_benchmark: build graspctl and graspd first" >&2; exit 2; }

work=$(mktemp -d)
server_pid=
cleanup() {
  if [ -n "$server_pid" ]; then kill "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

cp "$mesh" "$work/mesh.${mesh##*.}"
for seed in $(seq 1 "$plans"); do
  echo "{\"mesh\": \"mesh.${mesh##*.}\", \"seed\": $seed}"
done > "$work/manifest.jsonl"

"$graspd" --address 127.0.0.1:0 --port_file "$work/port" --workers "$workers" --queue 64 \
  --stats_log_seconds 0 2> "$work/graspd.log" &
server_pid=$!
for _ in $(seq 100); do [ -s "$work/port" ] && break; sleep 0.1; done
server=127.0.0.1:$(cat "$work/port")

now() { date +%s.%N; }
# run NAME OUT ARGS...: one batch, its wall time in seconds on stdout.
run() {
  local out=$1; shift
  rm -f "$out"
  local start end
  start=$(now)
  "$graspctl" batch --manifest "$work/manifest.jsonl" --out "$out" --r "$reach" "$@" \
    > "$work/last.log" 2>&1 || { cat "$work/last.log" >&2; exit 1; }
  end=$(now)
  [ "$(wc -l < "$out")" -eq "$plans" ] || { echo "batch_benchmark: $out has not $plans rows" >&2; exit 1; }
  echo "$end - $start" | bc -l
}
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
rate() { echo "$plans / $1" | bc -l; }

echo "mesh $(basename "$mesh"), $plans plans (r $reach, one run each), graspd --workers $workers, $rounds rounds"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
run "$work/warm.jsonl" --server "$server" --concurrency "$workers" > /dev/null  # builds the hierarchy

# Each round runs the three batches back to back, so a round's ratios compare runs under the
# same load from elsewhere; the medians of the per-round ratios are the figures.
: > "$work/ratio.txt"; : > "$work/ratio4.txt"; : > "$work/client_ms.txt"
for round in $(seq 1 "$rounds"); do
  if [ $((round % 2)) -eq 1 ]; then
    s=$(run "$work/s.jsonl" --server "$server" --concurrency "$workers")
    s4=$(run "$work/s4.jsonl" --server "$server" --concurrency $((2 * workers)))
    l=$(run "$work/l.jsonl" --concurrency "$workers")
  else  # the other order, so that a drift of the load favours neither
    l=$(run "$work/l.jsonl" --concurrency "$workers")
    s4=$(run "$work/s4.jsonl" --server "$server" --concurrency $((2 * workers)))
    s=$(run "$work/s.jsonl" --server "$server" --concurrency "$workers")
  fi
  # Per plan through the server: the row's wall time beyond the server's solve (the RPC, the
  # stream, the JSON, the row written), which idles a server worker when concurrency = workers.
  /usr/bin/python3 - "$work/s.jsonl" >> "$work/client_ms.txt" <<'PY'
import json, statistics, sys
rows = [json.loads(line) for line in open(sys.argv[1])]
extra = [r["seconds"] - r["result"]["service"]["solve_seconds"] for r in rows]
solve = [r["result"]["service"]["solve_seconds"] for r in rows]
print(f"{statistics.median(extra) * 1e3:.2f} {statistics.median(solve) * 1e3:.2f}")
PY
  # In-process rows have one build_seconds (the result's mesh object); the largest is the build.
  build_s=$(grep -o '"build_seconds":[0-9.eE+-]*' "$work/l.jsonl" | cut -d: -f2 | sort -g | tail -1)
  lnb=$(echo "$l - $build_s" | bc -l)
  printf 'round %d: server, concurrency %d: %.2f plans/s; concurrency %d: %.2f plans/s; in-process: %.2f plans/s, %.2f without its %.3f s build; overhead %+.1f %% / %+.1f %%\n' \
    "$round" "$workers" "$(rate "$s")" $((2 * workers)) "$(rate "$s4")" "$(rate "$l")" \
    "$(rate "$lnb")" "$build_s" "$(echo "($s / $lnb - 1) * 100" | bc -l)" "$(echo "($s4 / $lnb - 1) * 100" | bc -l)"
  echo "($s / $lnb - 1) * 100" | bc -l >> "$work/ratio.txt"
  echo "($s4 / $lnb - 1) * 100" | bc -l >> "$work/ratio4.txt"
done
printf 'median batch overhead (wall time through the server / in-process without the build - 1): concurrency %d %+.1f %%, concurrency %d %+.1f %%\n' \
  "$workers" "$(median < "$work/ratio.txt")" $((2 * workers)) "$(median < "$work/ratio4.txt")"
extra_ms=$(awk '{ print $1 }' "$work/client_ms.txt" | median)
solve_ms=$(awk '{ print $2 }' "$work/client_ms.txt" | median)
printf 'median per plan through the server (concurrency %d): %.2f ms beyond a %.2f ms solve (%.1f %%)\n' \
  "$workers" "$extra_ms" "$solve_ms" "$(echo "$extra_ms / $solve_ms * 100" | bc -l)"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
