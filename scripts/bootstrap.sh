#!/usr/bin/env bash
# Installs everything graspd needs on a fresh Debian 12 machine. Idempotent: run it again any time.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git time clang-format
  ccache  # scripts/compiler-cache.sh: rebuilds compile only what changed
  libabsl-dev libeigen3-dev libassimp-dev libcgal-dev libqhull-dev libnanoflann-dev zlib1g-dev
  libgtest-dev libgmock-dev libbenchmark-dev nlohmann-json3-dev
  libmeshoptimizer-dev  # bench/ only: meshoptimizer's simplifier, measured against ours
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler libssl-dev
  python3 python3-grpcio python3-protobuf libhiredis-dev redis-server
  libcivetweb-dev  # graspd --metrics_address: the Prometheus /metrics HTTP endpoint
  python3-matplotlib
  # pip install --no-build-isolation ./client/python into a venv (client/python/README.md)
  python3-venv python3-setuptools python3-wheel python3-numpy
)
# Only the tests need these, not the image's build stage (GRASPD_BOOTSTRAP_NO_NPM=1).
TEST_PACKAGES=(
  chromium python3-pil      # tests/viewer: headless screenshots of the HTML viewer, pixel checks
  clang libclang-rt-14-dev  # scripts/fuzz.sh: libFuzzer + ASan/UBSan runtimes
)
if [[ "${GRASPD_BOOTSTRAP_NO_NPM:-}" != 1 ]]; then
  PACKAGES+=("${TEST_PACKAGES[@]}")
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
# GRASPD_BOOTSTRAP_NO_NPM=1 (docker/Dockerfile's build stage): the build's apt packages only.
if [[ "${GRASPD_BOOTSTRAP_NO_NPM:-}" == 1 ]]; then
  echo "bootstrap: all ${#PACKAGES[@]} packages present (npm skipped: GRASPD_BOOTSTRAP_NO_NPM=1)"
  exit 0
fi
# npm (for buf, which lints proto/): this machine kind ships Node.js; elsewhere Debian's.
if ! command -v npm >/dev/null 2>&1; then
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends nodejs npm
fi
# The Node.js client's pinned dependencies (client/node/package-lock.json).
"$(dirname "$0")/install-npm-deps.sh" client/node
# The HTML viewer's pinned three.js + esbuild (client/viewer/package-lock.json).
"$(dirname "$0")/install-npm-deps.sh" client/viewer
echo "bootstrap: all ${#PACKAGES[@]} packages present, npm $(npm --version)"
