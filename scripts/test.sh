#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds, lints proto/ with buf, and runs every test (ctest,
# release build).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/bootstrap.sh
scripts/build.sh default
scripts/lint-proto.sh
ctest --preset default
