#!/usr/bin/env bash
# Compose test (scripts/test.sh runs it after the container test): brings up docker/compose.yaml
# (graspd + Redis) with Debian's podman-compose on a free 127.0.0.1 port, plans a grasp through
# the Python client, checks that the hierarchy landed in Redis (so graspd reached Redis by its
# service name), restarts graspd and checks that the same plan is then served from Redis
# (`hierarchy=redis` in its request log, nothing rebuilt), and takes everything down again.
#
# Needs root (rootful podman), the graspd image the container test built (localhost/graspd:dev;
# podman-compose builds it if missing, which takes minutes) and the Python stubs of a normal
# build. GRASPD_CONTAINER_TEST=0 skips it, like the container test.
set -euo pipefail
cd "$(dirname "$0")/.."

if [[ "${GRASPD_CONTAINER_TEST:-1}" == 0 ]]; then
  echo "compose-test: skipped (GRASPD_CONTAINER_TEST=0)"
  exit 0
fi
if [[ $(id -u) -ne 0 ]]; then
  exec sudo --preserve-env "$0" "$@"
fi

export GRASPD_PODMAN_CACHE="${GRASPD_PODMAN_CACHE:-/var/tmp/graspd-podman}"
stubs="${GRASPD_PYTHON_STUBS:-build/client/python/stubs}"
podman=(docker/podman.sh)
project="graspd-compose-test-$$"
start_all=$SECONDS
fail() {
  echo "compose-test: FAIL: $*" >&2
  exit 1
}
quiet() { grep -v 'unable to get systemd connection' >&2 || true; }
[[ -d "$stubs/graspd" ]] ||
  fail "no Python stubs in $stubs: build first (scripts/build.sh makes them)"

# 1. Tools: podman-compose, and the CNI dnsname plugin that makes service names resolve on
# podman's CNI network backend (Debian 12's default).
missing=()
for p in podman podman-compose golang-github-containernetworking-plugin-dnsname; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "compose-test: installing ${missing[*]}"
  timeout 600 apt-get -o DPkg::Lock::Timeout=300 update -qq
  DEBIAN_FRONTEND=noninteractive timeout 900 apt-get -o DPkg::Lock::Timeout=300 \
    install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

port="$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export GRASPD_PORT="$port"
compose() {
  timeout "${COMPOSE_TIMEOUT:-120}" podman-compose --podman-path "$PWD/docker/podman.sh" \
    --podman-build-args "--format docker" -p "$project" -f docker/compose.yaml "$@"
}
cleanup() {
  compose down >/dev/null 2>&1 || true
  # podman-compose 1.0.3 leaves the project's network behind.
  "${podman[@]}" network rm -f "${project}_default" >/dev/null 2>&1 || true
}
trap cleanup EXIT
# Left behind by a killed earlier run.
for old in $("${podman[@]}" network ls --format '{{.Name}}' | grep '^graspd-compose-test-' || true); do
  for c in $("${podman[@]}" ps -a --filter "network=$old" --format '{{.Names}}'); do
    "${podman[@]}" rm -f -t 0 "$c" >/dev/null 2>&1 || true
  done
  "${podman[@]}" network rm -f "$old" >/dev/null 2>&1 || true
done

# 2. Up (builds the redis image from docker/redis.Dockerfile if it is missing).
echo "compose-test: podman-compose -p $project up -d (graspd on 127.0.0.1:$port)"
up_log="$GRASPD_PODMAN_CACHE/compose-up.log"
COMPOSE_TIMEOUT=3600 compose up -d >"$up_log" 2>&1 || {
  tail -40 "$up_log" >&2
  fail "podman-compose up (log: $up_log)"
}
container_of() { # container_of SERVICE
  "${podman[@]}" ps -a --filter "label=com.docker.compose.project=$project" \
    --filter "label=com.docker.compose.service=$1" --format '{{.Names}}' | head -1
}
graspd="$(container_of graspd)"
redis="$(container_of redis)"
[[ -n "$graspd" && -n "$redis" ]] || fail "containers not found (graspd '$graspd', redis '$redis')"

wait_healthy() {
  for _ in $(seq 1 60); do
    timeout 10 "${podman[@]}" healthcheck run "$graspd" >/dev/null 2> >(quiet) && return 0
    sleep 0.5
  done
  "${podman[@]}" logs "$graspd" >&2 || true
  fail "$graspd never became healthy"
}
plan() {
  PYTHONPATH="$stubs:client/python" timeout 300 /usr/bin/python3 \
    client/python/examples/plan_grasp.py --server "127.0.0.1:$port" tests/data/meshes/spot.obj \
    --seed 5 --r 0.3 2>&1
}
wait_healthy
echo "compose-test: $graspd healthy; redis is $redis"

# 3. A plan; graspd writes the mesh and the hierarchy through to Redis.
first="$(plan)" || { echo "$first" >&2; fail "first plan"; }
# The grasp, without the times in parentheses.
best_first="$(grep -E '^best run ' <<<"$first" | sed 's/ *(.*//')" || { echo "$first" >&2; fail "no best run line"; }
echo "compose-test: first plan: $best_first"
keys="$("${podman[@]}" exec "$redis" redis-cli --scan --pattern 'graspd:v1:*')"
grep -q '^graspd:v1:mesh:' <<<"$keys" || fail "no mesh key in Redis (keys: $keys)"
grep -q '^graspd:v1:hier:' <<<"$keys" || fail "no hierarchy key in Redis (keys: $keys)"
echo "compose-test: Redis holds $(wc -l <<<"$keys") graspd keys"

# 4. A new graspd process (empty local caches): the hierarchy comes from Redis, not a rebuild.
"${podman[@]}" restart -t 15 "$graspd" >/dev/null 2> >(quiet) || fail "podman restart $graspd"
wait_healthy
second="$(plan)" || { echo "$second" >&2; fail "plan after the restart"; }
best_second="$(grep -E '^best run ' <<<"$second" | sed 's/ *(.*//')" || fail "no best run line after the restart"
[[ "$best_second" == "$best_first" ]] ||
  fail "the same plan differs after the restart: '$best_first' vs '$best_second'"
logs="$("${podman[@]}" logs --since 60s "$graspd" 2>&1)"
plan_line="$(grep 'rpc=Plan' <<<"$logs" | tail -1)"
grep -q 'hierarchy=redis' <<<"$plan_line" ||
  { echo "$logs" >&2; fail "the plan after the restart was not served from Redis: $plan_line"; }
echo "compose-test: after restart: $plan_line"

# 5. Down: graspd drains and exits 0.
compose stop >/dev/null 2>&1 || fail "podman-compose stop"
code="$("${podman[@]}" inspect --format '{{.State.ExitCode}}' "$graspd")"
[[ "$code" == 0 ]] || { "${podman[@]}" logs "$graspd" >&2; fail "graspd exit code $code"; }
echo "compose-test: OK in $((SECONDS - start_all)) s"
