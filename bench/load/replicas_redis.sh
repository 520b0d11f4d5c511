#!/usr/bin/env bash
# Three graspd replicas sharing one Redis on this machine, driven by graspd-load through gRPC
# round_robin, beside one replica alone with the same total worker count; prints throughput,
# latency and which replica built what (from the replicas' logs). bench/README.md has figures.
#
#   bench/load/replicas_redis.sh [BUILD_DIR] [DURATION_S]
set -euo pipefail
cd "$(dirname "$0")/../.."
build="${1:-build}"
duration="${2:-20}"
mesh=tests/data/meshes/stanford-bunny.obj
work=$(mktemp -d)
pids=()
redis_port=""
cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  [[ -n "$redis_port" ]] && redis-cli -p "$redis_port" shutdown nosave >/dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT

free_port() { /usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }

start_graspd() {  # name, extra flags...
  local name="$1"
  shift
  "$build/server/graspd" --address 127.0.0.1:0 --port_file "$work/$name.port" "$@" \
    2>"$work/$name.log" &
  pids+=($!)
  for _ in $(seq 1 500); do
    [[ -s "$work/$name.port" ]] && return 0
    sleep 0.02
  done
  echo "replicas_redis: $name did not start" >&2
  cat "$work/$name.log" >&2
  exit 1
}

load() {  # label, servers
  echo "== $1"
  "$build/bench/load/graspd-load" --server "$2" --mesh "$mesh" --reach_bound 0.133 \
    --streams 6 --duration_s "$duration" --mix plan=1 --json "$work/$1.json" | grep -E \
    "^(plan|throughput|status|server RSS)|OK" | head -12
}

redis_port=$(free_port)
redis-server --bind 127.0.0.1 --port "$redis_port" --save '' --appendonly no --daemonize yes \
  --pidfile "$work/redis.pid" >/dev/null
sleep 0.3

start_graspd alone --workers 2
load "one replica, 2 workers" "127.0.0.1:$(cat "$work/alone.port")"

servers=()
for r in a b c; do
  start_graspd "$r" --workers 1 --redis "127.0.0.1:$redis_port"
  servers+=("127.0.0.1:$(cat "$work/$r.port")")
done
load "three replicas, 1 worker each, shared Redis" "$(IFS=,; echo "${servers[*]}")"
for r in a b c; do
  plans=$(grep -c "rpc=Plan .*status=OK" "$work/$r.log" || true)
  echo "replica $r: $plans plans OK; hierarchy built $(grep -c 'hierarchy=built' "$work/$r.log" \
    || true), from redis $(grep -c 'hierarchy=redis' "$work/$r.log" || true); mesh loaded" \
    "$(grep -c 'load=built' "$work/$r.log" || true), from redis $(grep -c 'load=redis' \
    "$work/$r.log" || true)"
done
echo "redis keys: $(redis-cli -p "$redis_port" --scan --pattern 'graspd:*' | sort | tr '\n' ' ')"
