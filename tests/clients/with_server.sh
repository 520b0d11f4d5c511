#!/usr/bin/env bash
# Runs a command against a real graspd: starts GRASPD_BIN on a free 127.0.0.1 port, exports
# GRASPD_SERVER=127.0.0.1:PORT, runs the command, then drains the server with SIGTERM and checks
# it exits 0. The command's exit status is the script's (or 1 if the server misbehaved).
#
#   tests/clients/with_server.sh build/server/graspd [graspd flags...] -- python3 example.py
set -uo pipefail

graspd_bin="$1"
shift
server_flags=()
while [[ $# -gt 0 && "$1" != "--" ]]; do
  server_flags+=("$1")
  shift
done
[[ "${1:-}" == "--" ]] && shift
if [[ $# -eq 0 ]]; then
  echo "usage: with_server.sh GRASPD_BIN [graspd flags...] -- command args..." >&2
  exit 2
fi

work=$(mktemp -d)
server_pid=""
cleanup() {
  [[ -n "$server_pid" ]] && kill -9 "$server_pid" 2>/dev/null
  rm -rf "$work"
}
trap cleanup EXIT

"$graspd_bin" --address 127.0.0.1:0 --port_file "$work/port" --workers 2 "${server_flags[@]}" \
  2>"$work/server.log" &
server_pid=$!
for _ in $(seq 1 500); do
  [[ -s "$work/port" ]] && break
  if ! kill -0 "$server_pid" 2>/dev/null; then
    echo "with_server.sh: graspd exited during start-up:" >&2
    cat "$work/server.log" >&2
    server_pid=""
    exit 1
  fi
  sleep 0.02
done
if [[ ! -s "$work/port" ]]; then
  echo "with_server.sh: graspd wrote no port file within 10 s" >&2
  exit 1
fi
export GRASPD_SERVER="127.0.0.1:$(cat "$work/port")"

"$@"
rc=$?

kill -TERM "$server_pid"
for _ in $(seq 1 1000); do
  kill -0 "$server_pid" 2>/dev/null || break
  sleep 0.02
done
if kill -0 "$server_pid" 2>/dev/null; then
  echo "with_server.sh: graspd did not exit within 20 s of SIGTERM" >&2
  rc=1
else
  wait "$server_pid"
  server_rc=$?
  server_pid=""
  if [[ $server_rc -ne 0 ]]; then
    echo "with_server.sh: graspd exited with $server_rc" >&2
    rc=1
  fi
fi
if [[ $rc -ne 0 ]]; then
  echo "--- graspd log ---" >&2
  cat "$work/server.log" >&2
fi
exit $rc
