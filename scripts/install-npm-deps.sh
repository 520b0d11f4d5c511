#!/usr/bin/env bash
# Installs the pinned npm packages of one of our JavaScript folders from its package-lock.json
# into its node_modules with `npm ci`, when node_modules is missing or older than the lock file:
# client/node (the Node.js client: @grpc/grpc-js, @grpc/proto-loader) or client/viewer (the HTML
# viewer: three, esbuild). Idempotent and quiet: scripts/bootstrap.sh runs it for both, and the
# viewer's build (client/viewer/CMakeLists.txt) before bundling.
#
#   scripts/install-npm-deps.sh client/viewer
set -euo pipefail
if [[ $# -ne 1 || ! -f "$(dirname "$0")/../$1/package-lock.json" ]]; then
  echo "usage: $0 FOLDER   (a folder with a package-lock.json: client/node or client/viewer)" >&2
  exit 2
fi
folder=$1
cd "$(dirname "$0")/../$folder"
stamp=node_modules/.package-lock.json # written by npm after a successful install
if [[ -f "$stamp" && ! package-lock.json -nt "$stamp" ]]; then
  exit 0
fi
if ! command -v npm >/dev/null 2>&1; then
  echo "install-npm-deps: npm not found (scripts/bootstrap.sh installs it)" >&2
  exit 1
fi
# --prefer-offline: a machine that installed these once installs them without the network.
npm ci --no-audit --no-fund --prefer-offline --loglevel=error >/dev/null
echo "install-npm-deps: $folder dependencies installed ($(node -p "
  const p = require('./package.json');
  Object.keys({...p.dependencies, ...p.devDependencies})
      .map(n => n + ' ' + require('./node_modules/' + n + '/package.json').version).join(', ')"))"
