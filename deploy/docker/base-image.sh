#!/usr/bin/env bash
# Makes the local `debian:12` base image the Dockerfile starts from (tagged `debian:12-slim`
# too), without a registry: `debootstrap --variant=minbase bookworm` from the Debian mirror apt
# already uses, then `docker import`. Does nothing when the engine already has `debian:12`.
# Not needed when your Docker reaches a registry (`docker build` then pulls debian:12 itself).
#
# Usage: deploy/docker/base-image.sh [--force]   (root: debootstrap needs it)
#   DOCKER     the client to use (default: docker); DOCKER_HOST picks the engine as usual
#   COL_DEBIAN_MIRROR   the mirror (default: the first URIs: / deb line of apt's sources)
set -euo pipefail

docker=${DOCKER:-docker}
force=0
[[ "${1:-}" == --force ]] && force=1

if [[ $force -eq 0 ]] && "$docker" image inspect debian:12 >/dev/null 2>&1; then
  "$docker" image inspect debian:12-slim >/dev/null 2>&1 || "$docker" tag debian:12 debian:12-slim
  echo "base-image: debian:12 is present; nothing to do"
  exit 0
fi
command -v debootstrap >/dev/null || {
  echo "base-image: debootstrap is missing (apt-get install debootstrap)" >&2
  exit 1
}

mirror=${COL_DEBIAN_MIRROR:-}
if [[ -z $mirror ]]; then
  # The main archive (not -security), as apt is configured on this machine.
  mirror=$(cat /etc/apt/sources.list.d/*.sources 2>/dev/null |
    awk '/^URIs:/ {for (i = 2; i <= NF; i++) if ($i !~ /security/) {print $i; exit}}')
fi
if [[ -z $mirror ]]; then
  mirror=$(awk '$1 == "deb" && $0 !~ /security/ {for (i = 2; i <= NF; i++) if ($i ~ /^https?:/) {print $i; exit}}' \
    /etc/apt/sources.list 2>/dev/null || true)
fi
mirror=${mirror:-http://deb.debian.org/debian}

rootfs=$(mktemp -d /tmp/col-base-image.XXXXXX)
trap 'rm -rf "$rootfs"' EXIT
start=$(date +%s)
echo "base-image: debootstrap --variant=minbase bookworm from $mirror"
debootstrap --variant=minbase bookworm "$rootfs" "$mirror" >"$rootfs.log" 2>&1 || {
  tail -20 "$rootfs.log" >&2
  rm -f "$rootfs.log"
  exit 1
}
rm -f "$rootfs.log"
# What an image does not carry: downloaded packages, package lists, the build host's names.
rm -rf "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/lib/apt/lists/* "$rootfs"/tmp/*
: >"$rootfs/etc/hostname"
: >"$rootfs/etc/resolv.conf"
tar --numeric-owner -C "$rootfs" -c . | "$docker" import \
  --change 'CMD ["bash"]' --change 'ENV LANG=C.UTF-8' - debian:12 >/dev/null
"$docker" tag debian:12 debian:12-slim
size=$("$docker" image inspect -f '{{.Size}}' debian:12)
echo "base-image: debian:12 and debian:12-slim made in $(($(date +%s) - start)) s, $((size / 1000000)) MB"
