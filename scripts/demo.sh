#!/usr/bin/env bash
# The main job: set up a fresh Debian 12 machine, build, and plan a grasp on the bundled bunny,
# printing every level of the hierarchy as it is refined. Extra arguments go to `graspctl plan`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/bootstrap.sh
scripts/build.sh default
exec build/client/graspctl plan tests/data/meshes/stanford-bunny.obj --r 0.133 --seed 1 "$@"
