#!/usr/bin/env bash
# Configures and builds a CMake preset (default: the release build in build/).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/compiler-cache.sh
preset="${1:-default}"
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j "$(nproc)"
