#!/usr/bin/env bash
# Fair scheduling (bench/README.md, "Fairness"): how long a 1-restart plan waits for a worker
# while a many-restart plan runs on the same graspd, and how much faster that many-restart plan
# runs on 2 workers than on 1.
#
#   bench/fairness/fairness_benchmark.sh [--mesh PATH] [--small N] [--big-restarts B]
#                                        [--scaling-restarts S] [--rounds R] [--build DIR]
#                                        [--graspd PATH]
# Defaults: tests/data/meshes/stanford-bunny.obj, r = 0.133, 20 small plans behind a
# 10,000-restart plan on `graspd --workers 2`; scaling: a 200-restart plan on --workers 1 and
# 2, 3 rounds alternating. --graspd runs another graspd binary (e.g. an older build) with the
# same graspctl, for side-by-side figures.
#
# What is measured: the small plans' PlanResult.queue_seconds (time from the request's
# arrival to a worker starting it, reported by the server), printed one per plan with the
# median and maximum; and the big plan's wall time on each worker count.
set -euo pipefail

root=$(cd "$(dirname "$0")/../.." && pwd)
mesh=$root/tests/data/meshes/stanford-bunny.obj
small=20 big=10000 scaling=200 rounds=3 build=$root/build graspd=
while [ $# -gt 0 ]; do
  case $1 in
    --mesh) mesh=$2; shift 2 ;;
    --small) small=$2; shift 2 ;;
    --big-restarts) big=$2; shift 2 ;;
    --scaling-restarts) scaling=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --graspd) graspd=$2; shift 2 ;;
    *) echo "fairness_benchmark: unknown argument $1" >&2; exit 2 ;;
  esac
done
graspctl=$build/client/graspctl
graspd=${graspd:-$build/server/graspd}
[ -x "$graspctl" ] && [ -x "$graspd" ] || { echo "fairness_benchmark: build graspctl and graspd first" >&2; exit 2; }

work=$(mktemp -d)
server_pid= big_pid=
stop_server() {
  if [ -n "$big_pid" ]; then kill "$big_pid" 2>/dev/null || true; wait "$big_pid" 2>/dev/null || true; big_pid=; fi
  if [ -n "$server_pid" ]; then kill "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true; server_pid=; fi
}
trap 'stop_server; rm -rf "$work"' EXIT

# start_server WORKERS: a fresh graspd holding the mesh's hierarchy (one warm-up plan).
start_server() {
  rm -f "$work/port"
  "$graspd" --address 127.0.0.1:0 --port_file "$work/port" --workers "$1" --queue 64 \
    --stats_log_seconds 0 2> "$work/graspd.log" &
  server_pid=$!
  for _ in $(seq 100); do [ -s "$work/port" ] && break; sleep 0.1; done
  server=127.0.0.1:$(cat "$work/port")
  "$graspctl" plan "$mesh" --server "$server" --r 0.133 --seed 1 > /dev/null
}
field() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['service'][sys.argv[2]])" "$@"; }
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
now() { date +%s.%N; }

echo "mesh $(basename "$mesh"), r 0.133, graspd $graspd"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"

# 1. Queue wait behind a big plan, 2 workers.
start_server 2
"$graspctl" plan "$mesh" --server "$server" --r 0.133 --restarts "$big" --seed 7 > /dev/null 2>&1 &
big_pid=$!
sleep 2  # the big plan holds both workers by now
: > "$work/queue.txt"
for seed in $(seq 1 "$small"); do
  "$graspctl" plan "$mesh" --server "$server" --r 0.133 --seed "$seed" --json "$work/small.json" > /dev/null
  q=$(field "$work/small.json" queue_seconds)
  echo "small plan seed $seed: queue $q s"
  echo "$q" >> "$work/queue.txt"
done
kill -0 "$big_pid" 2>/dev/null && echo "(the $big-restart plan was still running after the last small plan)"
stop_server
echo "queue wait behind a $big-restart plan: median $(median < "$work/queue.txt") s, max $(sort -g "$work/queue.txt" | tail -1) s ($small plans)"

# 2. One many-restart plan alone: 1 worker against 2, alternating.
: > "$work/ratio.txt"
for round in $(seq 1 "$rounds"); do
  declare -A wall=()
  for workers in 1 2; do
    start_server "$workers"
    start=$(now)
    "$graspctl" plan "$mesh" --server "$server" --r 0.133 --restarts "$scaling" --seed 3 > /dev/null
    end=$(now)
    wall[$workers]=$(echo "$end - $start" | bc -l)
    stop_server
  done
  ratio=$(echo "${wall[1]} / ${wall[2]}" | bc -l)
  printf 'round %d: %d restarts, 1 worker %.2f s, 2 workers %.2f s, speed-up %.2fx\n' \
    "$round" "$scaling" "${wall[1]}" "${wall[2]}" "$ratio"
  echo "$ratio" >> "$work/ratio.txt"
done
printf 'speed-up of a %d-restart plan on 2 workers over 1: median %.2fx (%d rounds)\n' \
  "$scaling" "$(median < "$work/ratio.txt")" "$rounds"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
