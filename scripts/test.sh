#!/usr/bin/env bash
# The full gate (the README's test command, and CI's): sets up a fresh Debian 12 machine, builds,
# lints proto/ with buf, and runs every test (ctest, release build; all again under ASan + UBSan
# but the tests labelled slow, which run once, in the release build; the tests labelled tsan
# under ThreadSanitizer; 60 s per libFuzzer target, as many at once as there are cores),
# then the container and compose tests (scripts/container-test.sh and
# compose-test.sh) and the deploy/ validation (scripts/validate-deploy.sh). It prints how long
# each step took.
#
#   scripts/test.sh --quick   # the development loop: the release build and every ctest but the
#                             # tests labelled slow (a few minutes once built; README "Tests")
set -euo pipefail
cd "$(dirname "$0")/.."
gate_start=$SECONDS
step_start=$SECONDS
# Prints how long the step that just ended took, and the total so far.
step() {
  echo "test.sh: $1 took $((SECONDS - step_start)) s ($((SECONDS - gate_start)) s in all)"
  step_start=$SECONDS
}
if [[ "${1:-}" == --quick ]]; then
  scripts/build.sh default
  step "release build"
  ctest --preset quick
  step "ctest (quick: all but the tests labelled slow)"
  exit 0
elif (($#)); then
  echo "usage: scripts/test.sh [--quick]" >&2
  exit 2
fi
scripts/bootstrap.sh
step bootstrap
scripts/build.sh default
step "release build"
scripts/lint-proto.sh
step "buf lint"
# bootstrap.sh installed chromium: the viewer's screenshot test must run, not skip.
# ctest also pip-installs client/python into a fresh virtual environment
# (build/client/python/venv, --system-site-packages, --no-build-isolation, no package index) and
# runs the Python client's tests with it against a real graspd (tests/clients/python.cmake).
GRASPD_REQUIRE_CHROMIUM=1 ctest --preset default
step "ctest (release)"
# Every unit and integration test again under AddressSanitizer + UndefinedBehaviorSanitizer
# (graspd processes stopped with SIGTERM there, so LeakSanitizer checks them at exit), but the
# tests labelled slow: the release run above ran them.
scripts/build.sh asan
step "ASan build"
ctest --preset asan
step "ctest (ASan)"
# ThreadSanitizer on the threaded core code (the tests labelled tsan; README "Layout" says why
# only those).
scripts/build.sh tsan
step "TSan build"
ctest --preset tsan
step "ctest (TSan)"
# libFuzzer (clang, ASan + UBSan) on the upload -> load -> validate -> hierarchy path and on
# request decoding, and on the OBJ, PLY, STL and OFF readers, 60 s each (tests/fuzz/README.md).
FUZZ_SEED=1 scripts/fuzz.sh 60
step fuzz
# The container image (docker/): build, health, a plan through the Python client, SIGTERM drain.
# Needs root for podman; GRASPD_CONTAINER_TEST=0 skips it.
scripts/container-test.sh
step "container test"
# docker/compose.yaml (graspd + Redis) with podman-compose: a plan, the hierarchy in Redis, and
# after a graspd restart the same plan served from Redis.
scripts/compose-test.sh
step "compose test"
# deploy/: render every overlay, validate it against the Kubernetes schemas and our rules, and
# run the dev Deployment with `podman kube play` on the image the container test built.
scripts/validate-deploy.sh
step "deploy validation"
