#!/usr/bin/env bash
# Lints proto/ with buf (STANDARD rules, proto/buf.yaml). buf comes from npm, pinned in
# tools/buf/package.json and installed into tools/buf/node_modules on first use.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ ! -x tools/buf/node_modules/.bin/buf ]]; then
  (cd tools/buf && npm install --no-audit --no-fund --loglevel=error >/dev/null)
fi
tools/buf/node_modules/.bin/buf lint proto
echo "buf lint: proto/ is clean ($(tools/buf/node_modules/.bin/buf --version))"
