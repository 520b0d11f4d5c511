#!/usr/bin/env bash
# Container test (scripts/test.sh runs it after ctest): builds docker/Dockerfile with podman,
# runs the image on 127.0.0.1:FREEPORT (non-root, read-only root filesystem, no tmpfs, no
# capabilities), waits for its HEALTHCHECK to pass, plans a grasp through
# the Python client, then `podman stop`s it and checks it drained and exited 0. Prints the image
# size and the time of every step.
#
# Idempotent: installs podman & co. only when missing, makes the Debian base image only when
# missing (docker/base-image.sh), and keeps podman's storage in $GRASPD_PODMAN_CACHE
# (default /var/tmp/graspd-podman), so a second run reuses the image layers. Every step is
# bounded by `timeout`; the container is removed on any exit.
#
# Needs root (rootful podman) and the Python stubs of a normal build (build/client/python/stubs,
# or $GRASPD_PYTHON_STUBS). GRASPD_CONTAINER_TEST=0 skips it (prints why, exits 0).
set -euo pipefail
cd "$(dirname "$0")/.."

if [[ "${GRASPD_CONTAINER_TEST:-1}" == 0 ]]; then
  echo "container-test: skipped (GRASPD_CONTAINER_TEST=0)"
  exit 0
fi

# Rootful podman: re-run as root (keeping the environment) when started by another user.
if [[ $(id -u) -ne 0 ]]; then
  exec sudo --preserve-env "$0" "$@"
fi

export GRASPD_PODMAN_CACHE="${GRASPD_PODMAN_CACHE:-/var/tmp/graspd-podman}"
image="${GRASPD_IMAGE:-localhost/graspd:dev}"
stubs="${GRASPD_PYTHON_STUBS:-build/client/python/stubs}"
podman=(docker/podman.sh)
name="graspd-container-test-$$"
start_all=$SECONDS
times=()
step_start=$SECONDS
step() { # step NAME: records the time since the previous step under NAME
  times+=("$(printf '%-12s %4d s' "$1" $((SECONDS - step_start)))")
  step_start=$SECONDS
}
fail() {
  echo "container-test: FAIL: $*" >&2
  exit 1
}
# podman without systemd logs an error for every healthcheck timer it cannot make; the checks
# still run on demand (`podman healthcheck run`), which is what this test uses.
quiet() { grep -v 'unable to get systemd connection' >&2 || true; }

[[ -d "$stubs/graspd" ]] ||
  fail "no Python stubs in $stubs: build first (scripts/build.sh makes them)"

# 1. Tools. podman-compose is not needed here (see docker/README.md).
missing=()
for p in podman runc catatonit debootstrap; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "container-test: installing ${missing[*]}"
  timeout 600 apt-get -o DPkg::Lock::Timeout=300 update -qq
  DEBIAN_FRONTEND=noninteractive timeout 900 apt-get -o DPkg::Lock::Timeout=300 \
    install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
step install

# Containers a killed earlier run left behind.
for old in $("${podman[@]}" ps -a --filter label=graspd-container-test --format '{{.Names}}' \
  2>/dev/null); do
  "${podman[@]}" rm -f -t 0 "$old" >/dev/null 2>&1 || true
done
cleanup() {
  "${podman[@]}" rm -f -t 0 "$name" >/dev/null 2>&1 || true
}
trap cleanup EXIT

# 2. Base image (debootstrap; skipped when present), 3. the graspd image.
timeout 1800 docker/base-image.sh
step base-image
echo "container-test: podman build -f docker/Dockerfile -t $image ."
build_log="$GRASPD_PODMAN_CACHE/build.log"
if ! timeout 3600 "${podman[@]}" build --format docker --layers -f docker/Dockerfile \
  -t "$image" . >"$build_log" 2>&1; then
  tail -40 "$build_log" >&2
  fail "podman build (log: $build_log)"
fi
step build

# 4. Run it on a free loopback port (-p 127.0.0.1:PORT:50051), locked down as deploy/ runs it:
# read-only root filesystem with no tmpfs at all (graspd writes nothing; podman's default
# --read-only-tmpfs would add writable /tmp, /var/tmp and /run), every capability dropped, no
# privilege escalation.
port="$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
"${podman[@]}" run -d --name "$name" --label graspd-container-test=1 \
  --read-only --read-only-tmpfs=false --cap-drop=all --security-opt=no-new-privileges \
  -p "127.0.0.1:$port:50051" "$image" --workers 2 >/dev/null 2> >(quiet) ||
  fail "podman run"
# 5. Wait for the image's HEALTHCHECK (graspctl health inside the container) to pass.
healthy=""
for _ in $(seq 1 60); do
  if timeout 10 "${podman[@]}" healthcheck run "$name" >/dev/null 2> >(quiet); then
    healthy=1
    break
  fi
  [[ "$("${podman[@]}" inspect --format '{{.State.Running}}' "$name")" == true ]] || break
  sleep 0.5
done
if [[ -z "$healthy" ]]; then
  "${podman[@]}" logs "$name" >&2 || true
  fail "the container never became healthy"
fi
status="$("${podman[@]}" inspect --format '{{.State.Health.Status}}' "$name")"
[[ "$status" == healthy ]] || fail "health status '$status', want healthy"
user="$("${podman[@]}" exec "$name" id -u)"
[[ "$user" != 0 ]] || fail "graspd runs as root in the container"
pid1="$("${podman[@]}" exec "$name" cat /proc/1/comm)"
[[ "$("${podman[@]}" inspect --format '{{.HostConfig.ReadonlyRootfs}}' "$name")" == true ]] ||
  fail "the container's root filesystem is not read-only"
if "${podman[@]}" exec "$name" touch /tmp/graspd-write-probe 2>/dev/null; then
  fail "the container could write /tmp: want a read-only filesystem without tmpfs"
fi
echo "container-test: $name on 127.0.0.1:$port is $status (uid $user, PID 1 $pid1, read-only root)"
step start

# 6. A plan through the Python client, from the host.
out="$(PYTHONPATH="$stubs:client/python" timeout 300 /usr/bin/python3 \
  client/python/examples/plan_grasp.py --server "127.0.0.1:$port" tests/data/meshes/spot.obj \
  --restarts 2 --seed 3 --r 0.3 2>&1)" || { echo "$out" >&2; fail "plan_grasp.py"; }
echo "$out" | sed 's/^/  /'
levels="$(grep -cE '^run [0-9]+ level [0-9]+/[0-9]+ ' <<<"$out" || true)"
((levels >= 2)) || fail "plan_grasp.py printed $levels level lines"
grep -qE '^best run [0-9]+: faces ' <<<"$out" || fail "plan_grasp.py printed no best run line"
step plan

# 7. podman stop: SIGTERM, graspd drains and exits 0 well within the 15 s grace.
stop_start=$(date +%s%N)
timeout 60 "${podman[@]}" stop -t 15 "$name" >/dev/null 2> >(quiet) || fail "podman stop"
stop_ms=$((($(date +%s%N) - stop_start) / 1000000))
code="$("${podman[@]}" inspect --format '{{.State.ExitCode}}' "$name")"
logs="$("${podman[@]}" logs "$name" 2>&1)"
[[ "$code" == 0 ]] || { echo "$logs" >&2; fail "exit code $code after podman stop, want 0"; }
grep -q 'drained' <<<"$logs" || { echo "$logs" >&2; fail "no 'drained' in the logs"; }
((stop_ms < 10000)) || fail "podman stop took $stop_ms ms"
echo "container-test: podman stop: exit $code in $stop_ms ms; log: $(grep drained <<<"$logs")"
step stop

size="$("${podman[@]}" image inspect --format '{{.Size}}' "$image")"
echo "container-test: image $image $((size / 1000000)) MB ($size bytes)"
printf '  %s\n' "${times[@]}"
echo "container-test: OK in $((SECONDS - start_all)) s"
