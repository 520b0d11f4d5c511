#!/usr/bin/env bash
# Installs the HTML viewer's pinned npm packages (client/viewer/package-lock.json: three and
# esbuild) into client/viewer/node_modules with `npm ci`, when node_modules is missing or older
# than the lock file. Idempotent and quiet: scripts/bootstrap.sh runs it, and so does the build
# (client/viewer/CMakeLists.txt) before bundling.
set -euo pipefail
cd "$(dirname "$0")/../client/viewer"
stamp=node_modules/.package-lock.json # written by npm after a successful install
if [[ -f "$stamp" && ! package-lock.json -nt "$stamp" ]]; then
  exit 0
fi
if ! command -v npm >/dev/null 2>&1; then
  echo "install-viewer-deps: npm not found (scripts/bootstrap.sh installs it)" >&2
  exit 1
fi
# --prefer-offline: a machine that installed these once builds without the network.
npm ci --no-audit --no-fund --prefer-offline --loglevel=error >/dev/null
echo "install-viewer-deps: client/viewer dependencies installed ($(node -p \
  "['three','esbuild'].map(n => n + ' ' + require('./node_modules/' + n + '/package.json').version).join(', ')"))"
