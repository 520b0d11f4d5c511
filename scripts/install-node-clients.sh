#!/usr/bin/env bash
# Installs the Node.js client's pinned npm dependencies (client/node/package-lock.json) into
# client/node/node_modules with `npm ci`, when node_modules is missing or older than the lock
# file. Idempotent and quiet: run it any time (scripts/bootstrap.sh does).
set -euo pipefail
cd "$(dirname "$0")/../client/node"
stamp=node_modules/.package-lock.json # written by npm after a successful install
if [[ -f "$stamp" && ! package-lock.json -nt "$stamp" ]]; then
  exit 0
fi
if ! command -v npm >/dev/null 2>&1; then
  echo "install-node-clients: npm not found (scripts/bootstrap.sh installs it)" >&2
  exit 1
fi
npm ci --no-audit --no-fund --loglevel=error >/dev/null
echo "install-node-clients: client/node dependencies installed ($(node -p \
  "['@grpc/grpc-js','@grpc/proto-loader'].map(n => n + ' ' + require('./node_modules/' + n + '/package.json').version).join(', ')"))"
