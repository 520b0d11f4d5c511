#!/usr/bin/env bash
# Makes the base image docker/Dockerfile builds FROM, docker.io/library/debian:bookworm-slim,
# when no registry is reachable: debootstrap a minbase Debian 12 from this machine's apt mirror,
# trim it the way the official -slim image is trimmed (no docs, man pages, locales, apt lists or
# .deb cache; dpkg keeps excluding them in later apt-get installs), and `podman import` it.
# Does nothing when the image exists already (--force rebuilds it). Needs root and debootstrap.
# Uses docker/podman.sh, so the image lands in $GRASPD_PODMAN_CACHE's storage.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
podman="$here/podman.sh"
image="docker.io/library/debian:bookworm-slim"
if [[ "${1:-}" != "--force" ]] && "$podman" image exists "$image"; then
  echo "base-image: $image present"
  exit 0
fi

# The mirror: the first URI of this machine's Debian sources (deb822 or one-line format).
mirror="$(sed -n 's/^URIs:[[:space:]]*\([^[:space:]]*\).*/\1/p' /etc/apt/sources.list.d/*.sources 2>/dev/null | head -1)"
if [[ -z "$mirror" ]]; then
  mirror="$(awk '$1 == "deb" && $0 !~ /security/ {print $2; exit}' /etc/apt/sources.list 2>/dev/null || true)"
fi
mirror="${mirror:-http://deb.debian.org/debian}"

cache="${GRASPD_PODMAN_CACHE:-/var/tmp/graspd-podman}"
mkdir -p "$cache"
rootfs="$(mktemp -d "$cache/rootfs.XXXXXX")"
trap 'rm -rf "$rootfs"' EXIT
echo "base-image: debootstrap --variant=minbase bookworm from $mirror"
timeout 1200 debootstrap --variant=minbase bookworm "$rootfs" "$mirror" >"$cache/debootstrap.log" 2>&1 ||
  { tail -20 "$cache/debootstrap.log" >&2; echo "base-image: debootstrap failed" >&2; exit 1; }

# apt inside the image uses the same suites as this machine (updates and security included).
if compgen -G "/etc/apt/sources.list.d/*.sources" >/dev/null; then
  cp /etc/apt/sources.list.d/*.sources "$rootfs/etc/apt/sources.list.d/"
  rm -f "$rootfs/etc/apt/sources.list"
fi
# What the official -slim image does: keep docs, man pages and locales out, and no apt caches.
cat >"$rootfs/etc/dpkg/dpkg.cfg.d/docker-slim" <<'CFG'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/groff/*
path-exclude /usr/share/info/*
path-exclude /usr/share/lintian/*
path-exclude /usr/share/linda/*
path-exclude /usr/share/locale/*
CFG
cat >"$rootfs/etc/apt/apt.conf.d/docker-clean" <<'CFG'
DPkg::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };
APT::Update::Post-Invoke { "rm -f /var/cache/apt/archives/*.deb /var/cache/apt/archives/partial/*.deb /var/cache/apt/*.bin || true"; };
Dir::Cache::pkgcache "";
Dir::Cache::srcpkgcache "";
CFG
echo 'APT::Install-Recommends "false";' >"$rootfs/etc/apt/apt.conf.d/docker-no-recommends"
find "$rootfs/usr/share/doc" -mindepth 1 -not -name copyright -not -type d -delete 2>/dev/null || true
find "$rootfs/usr/share/doc" -mindepth 1 -type d -empty -delete 2>/dev/null || true
rm -rf "$rootfs"/usr/share/{man,groff,info,lintian,linda,locale}/* \
  "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/cache/apt/*.bin \
  "$rootfs"/var/lib/apt/lists/* "$rootfs"/var/log/*.log "$rootfs"/var/log/apt/* \
  "$rootfs"/tmp/* "$rootfs"/root/.cache 2>/dev/null || true

tar --numeric-owner -C "$rootfs" -c . |
  "$podman" import --quiet --change 'CMD ["bash"]' - localhost/debian:bookworm >/dev/null
"$podman" tag localhost/debian:bookworm "$image"
echo "base-image: made $image ($(du -sh --exclude=proc "$rootfs" | cut -f1) from debootstrap)"
