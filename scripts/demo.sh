#!/usr/bin/env bash
# The main job: set up a fresh Debian 12 machine, build, then scripts/run-demo.sh: start the
# graspd server on its embedded default (127.0.0.1, in-process caches) and plan a grasp on the
# bundled bunny through the client, printing every level as the server streams it. Extra
# arguments go to `graspctl plan` (e.g. --restarts 4 --json plan.json).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/bootstrap.sh
scripts/build.sh default
exec scripts/run-demo.sh "$@"
