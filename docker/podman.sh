#!/usr/bin/env bash
# podman with this project's sandbox-safe settings: `docker/podman.sh ARGS...` runs `podman ARGS...`
# with
#   * CONTAINERS_CONF = $GRASPD_PODMAN_CACHE/containers.conf (written here, never in /etc):
#     runc + cgroupfs (crun rejects a hybrid cgroup layout) and ulimits no higher than the
#     sandbox's (raising rlimits is not permitted in some sandboxes);
#   * storage as flags, --root/--runroot under $GRASPD_PODMAN_CACHE (default
#     /var/tmp/graspd-podman), so layers survive between runs (a custom storage.conf made every
#     `run --rm` hang ~20 s here).
# On a normal Docker/podman host none of this is needed: use `docker`/`podman` directly.
set -euo pipefail
cache="${GRASPD_PODMAN_CACHE:-/var/tmp/graspd-podman}"
mkdir -p "$cache/root" "$cache/runroot"
conf="$cache/containers.conf"
want='[containers]
default_ulimits = ["nofile=20000:20000", "nproc=32768:32768"]

[engine]
runtime = "runc"
cgroup_manager = "cgroupfs"'
if [[ ! -f "$conf" || "$(cat "$conf")" != "$want" ]]; then
  printf '%s\n' "$want" >"$conf.tmp.$$" && mv -f "$conf.tmp.$$" "$conf"
fi
export CONTAINERS_CONF="$conf"
exec podman --root "$cache/root" --runroot "$cache/runroot" "$@"
