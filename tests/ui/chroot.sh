#!/usr/bin/env bash
# A Debian 13 (trixie) chroot with Blender 4.3 and its UI, Xvfb and Mesa,
# for the real-UI test stage. Cached between runs at $FT_CHROOT.
#   chroot.sh build          build (or reuse) the chroot
#   chroot.sh run CMD...     mount, run CMD inside (cwd /work), unmount
set -euo pipefail
ROOT=${FT_CHROOT:-/var/cache/fractal-tracer/trixie}
MIRROR=$(awk '/^URIs:/{print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || true)
MIRROR=${MIRROR:-http://deb.debian.org/debian}
# libegl1: blender -b renders through EGL (no X display).
PKGS="blender xvfb xauth libgl1-mesa-dri libegl-mesa0 libegl1 x11-apps imagemagick python3-openvdb"
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"

fail() { echo "ui-chroot: $*" >&2; exit 1; }

mounts() {
  $SUDO mkdir -p "$ROOT/proc" "$ROOT/dev" "$ROOT/sys" "$ROOT/work"
  mountpoint -q "$ROOT/proc" || $SUDO mount -t proc proc "$ROOT/proc"
  mountpoint -q "$ROOT/sys" || $SUDO mount -t sysfs sys "$ROOT/sys"
  if ! mountpoint -q "$ROOT/dev"; then $SUDO mount --rbind /dev "$ROOT/dev"; $SUDO mount --make-rslave "$ROOT/dev"; fi
}

unmounts() {
  for m in work dev sys proc; do
    mountpoint -q "$ROOT/$m" && $SUDO umount -R "$ROOT/$m" 2>/dev/null || $SUDO umount -lR "$ROOT/$m" 2>/dev/null || true
  done
}

build() {
  # Reuse the cached chroot if it holds exactly this package list.
  if [ -x "$ROOT/usr/bin/blender" ] && [ "$(cat "$ROOT/.ft-ready" 2>/dev/null)" = "$PKGS" ]; then
    echo "ui-chroot: reusing $ROOT"; return 0
  fi
  command -v debootstrap >/dev/null || { $SUDO apt-get update -qq && $SUDO apt-get install -y -qq debootstrap; } \
    || fail "cannot install debootstrap"
  $SUDO mkdir -p "$ROOT"
  if [ ! -x "$ROOT/usr/bin/apt-get" ]; then
    $SUDO debootstrap --variant=minbase trixie "$ROOT" "$MIRROR" >/tmp/ft-debootstrap.log 2>&1 \
      || fail "debootstrap trixie from $MIRROR failed (see /tmp/ft-debootstrap.log)"
  fi
  $SUDO cp /etc/resolv.conf "$ROOT/etc/resolv.conf"
  printf '#!/bin/sh\nexit 101\n' | $SUDO tee "$ROOT/usr/sbin/policy-rc.d" >/dev/null
  $SUDO chmod +x "$ROOT/usr/sbin/policy-rc.d"
  $SUDO ln -sf ../proc/self/mounts "$ROOT/etc/mtab"
  trap unmounts EXIT
  mounts
  $SUDO chroot "$ROOT" /bin/sh -c "apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $PKGS" \
    >/tmp/ft-chroot-apt.log 2>&1 || fail "installing Blender in the chroot failed (see /tmp/ft-chroot-apt.log)"
  echo "$PKGS" | $SUDO tee "$ROOT/.ft-ready" >/dev/null
  unmounts; trap - EXIT
  echo "ui-chroot: built $ROOT"
}

run() {
  [ -s "$ROOT/.ft-ready" ] || fail "no chroot at $ROOT: run '$0 build' first"
  local work=$1; shift
  trap unmounts EXIT
  mounts
  mountpoint -q "$ROOT/work" || $SUDO mount --bind "$work" "$ROOT/work"
  $SUDO chroot "$ROOT" /usr/bin/env -i HOME=/root PATH=/usr/bin:/bin LANG=C.UTF-8 /bin/sh -c "cd /work && $*"
}

case "${1:-}" in
  build) build ;;
  run) shift; run "$@" ;;
  *) fail "usage: $0 build | run WORKDIR CMD..." ;;
esac
