#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds, lints proto/ with buf, and runs every test (ctest,
# release build; all again under ASan + UBSan; the tests labelled tsan under ThreadSanitizer;
# 60 s per libFuzzer target),
# then the container and compose tests (scripts/container-test.sh and
# compose-test.sh) and the deploy/ validation (scripts/validate-deploy.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/bootstrap.sh
scripts/build.sh default
scripts/lint-proto.sh
# bootstrap.sh installed chromium: the viewer's screenshot test must run, not skip.
# ctest also pip-installs client/python into a fresh virtual environment
# (build/client/python/venv, --system-site-packages, --no-build-isolation, no package index) and
# runs the Python client's tests with it against a real graspd (tests/clients/python.cmake).
GRASPD_REQUIRE_CHROMIUM=1 ctest --preset default
# Every unit and integration test again under AddressSanitizer + UndefinedBehaviorSanitizer
# (graspd processes stopped with SIGTERM there, so LeakSanitizer checks them at exit).
scripts/build.sh asan
ctest --preset asan
# ThreadSanitizer on the threaded core code (the tests labelled tsan; README "Layout" says why
# only those).
scripts/build.sh tsan
ctest --preset tsan
# libFuzzer (clang, ASan + UBSan) on the upload -> load -> validate -> hierarchy path and on
# request decoding, and on the OBJ, PLY, STL and OFF readers, 60 s each (tests/fuzz/README.md).
FUZZ_SEED=1 scripts/fuzz.sh 60
# The container image (docker/): build, health, a plan through the Python client, SIGTERM drain.
# Needs root for podman; GRASPD_CONTAINER_TEST=0 skips it.
scripts/container-test.sh
# docker/compose.yaml (graspd + Redis) with podman-compose: a plan, the hierarchy in Redis, and
# after a graspd restart the same plan served from Redis.
scripts/compose-test.sh
# deploy/: render every overlay, validate it against the Kubernetes schemas and our rules, and
# run the dev Deployment with `podman kube play` on the image the container test built.
scripts/validate-deploy.sh
