#!/bin/sh
# Installs the Debian 12 packages hpmseis needs (as root). Idempotent and quiet when
# everything is already installed.
set -eu
PACKAGES="build-essential cmake libeigen3-dev libcgal-dev libgmsh-dev gmsh libvtk9-dev \
libtomlplusplus-dev libcli11-dev libgtest-dev libgdal-dev libproj-dev python3-numpy python3-scipy \
python3-meshio python3-matplotlib python3-pandas python3-gdal libx11-dev"
# ParaView for the pvbatch tests, installed without its Recommends: python3-paraview (pvbatch's
# Python modules) conflicts with python3-vtk9, which libvtk9-dev needs, and apt would remove
# libvtk9-dev to install it. The package is unpacked (not installed) to PV_DIR instead.
PV_PACKAGES="paraview xvfb xauth"
PV_DIR=${HPMSEIS_PV_DIR:-/opt/hpmseis-pv}

is_installed() {
  dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q "install ok installed"
}
missing=""
for p in $PACKAGES; do
  is_installed "$p" || missing="$missing $p"
done
pv_missing=""
for p in $PV_PACKAGES; do
  is_installed "$p" || pv_missing="$pv_missing $p"
done
# The unpacked modules must be the installed paraview's version (they link its libraries).
unpacked() { cat "$PV_DIR/.version" 2>/dev/null || true; }
pv_version() { dpkg-query -W -f='${Version}' paraview 2>/dev/null || true; }
need_unpack=1
[ -z "$pv_missing" ] && [ "$(unpacked)" = "$(pv_version)" ] && need_unpack=0
[ -z "$missing$pv_missing" ] && [ "$need_unpack" -eq 0 ] && exit 0

if [ "$(id -u)" -ne 0 ]; then
  [ -n "$missing$pv_missing" ] && echo "hpmseis: these Debian packages are missing:$missing$pv_missing" >&2
  [ "$need_unpack" -eq 1 ] && [ -z "$pv_missing" ] &&
    echo "hpmseis: $PV_DIR does not hold python3-paraview $(pv_version) (found: '$(unpacked)')" >&2
  echo "hpmseis: run this script as root (or install them with apt-get)" >&2
  exit 1
fi
if is_installed python3-paraview; then
  echo "hpmseis: python3-paraview is installed; it conflicts with libvtk9-dev (through python3-vtk9)." >&2
  echo "hpmseis: remove it (apt-get remove python3-paraview); this script unpacks it to $PV_DIR instead" >&2
  exit 1
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
# --no-remove: abort rather than let a conflict remove an installed package (libvtk9-dev).
if [ -n "$missing" ]; then
  echo "hpmseis: installing Debian packages:$missing"
  # shellcheck disable=SC2086
  apt-get install -y -qq --no-remove $missing >/dev/null
fi
if [ -n "$pv_missing" ]; then
  echo "hpmseis: installing Debian packages (without recommends):$pv_missing"
  # shellcheck disable=SC2086
  apt-get install -y -qq --no-remove --no-install-recommends $pv_missing >/dev/null
fi
version=$(pv_version)
if [ "$(unpacked)" != "$version" ]; then
  echo "hpmseis: unpacking python3-paraview $version to $PV_DIR"
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  chown _apt "$tmp" 2>/dev/null || true  # apt downloads as _apt; avoids the "unsandboxed" warning
  (cd "$tmp" && apt-get download -qq "python3-paraview=$version" >/dev/null)
  # Unpack beside the old tree, then swap, so a failed unpack leaves no half-new tree.
  rm -rf "$PV_DIR.new"
  dpkg -x "$tmp"/python3-paraview_*.deb "$PV_DIR.new"
  echo "$version" > "$PV_DIR.new/.version"
  rm -rf "$PV_DIR"
  mv "$PV_DIR.new" "$PV_DIR"
fi
echo "hpmseis: packages installed"
