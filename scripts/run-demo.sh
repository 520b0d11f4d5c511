#!/usr/bin/env bash
# The main job on an existing build (scripts/demo.sh sets up and builds first): starts
# build/server/graspd on 127.0.0.1 (a free port, in-process caches), checks its health, plans a
# grasp on the bundled bunny with `graspctl plan --server`, which prints every level as the
# server streams it, prints the server's request log and stops the server (SIGTERM drain).
# Extra arguments go to `graspctl plan`. BUILD_DIR overrides build/.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${BUILD_DIR:-build}"

work=$(mktemp -d)
server_pid=""
stop_server() {
  if [[ -n "$server_pid" ]]; then
    kill -TERM "$server_pid" 2>/dev/null || true
    wait "$server_pid" 2>/dev/null || true
  fi
  rm -rf "$work"
}
trap stop_server EXIT

"$build/server/graspd" --address 127.0.0.1:0 --port_file "$work/port" 2>"$work/graspd.log" &
server_pid=$!
for _ in $(seq 1 500); do
  [[ -s "$work/port" ]] && break
  kill -0 "$server_pid" 2>/dev/null || { cat "$work/graspd.log" >&2; exit 1; }
  sleep 0.02
done
[[ -s "$work/port" ]] || { echo "demo: graspd wrote no port within 10 s" >&2; exit 1; }
server="127.0.0.1:$(cat "$work/port")"

"$build/client/graspctl" health --server "$server"
"$build/client/graspctl" plan tests/data/meshes/stanford-bunny.obj --server "$server" \
  --r 0.133 --seed 1 "$@"
echo "--- the server's log (one line per request) ---"
cat "$work/graspd.log"
