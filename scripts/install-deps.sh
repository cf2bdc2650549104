#!/bin/sh
# install-deps.sh: the one place that lists the Debian packages libarrest's build and tests need.
# Usage: scripts/install-deps.sh [--check]
#   --check  only report which packages are missing (exit 1 if any), install nothing.
# Runs apt-get through sudo when not root. Safe to run repeatedly: installed packages are skipped.
set -eu

# Build and unit tests
PKGS="build-essential pkg-config libcmocka-dev clang"
# libFuzzer and the sanitizer runtimes for clang (fuzz targets, issue 9)
PKGS="$PKGS libclang-rt-14-dev"
# Reference numerics for test vectors (python3-scipy) and plots (gnuplot-nox)
PKGS="$PKGS python3 python3-numpy python3-scipy gnuplot-nox"
# Middleware for publishing (Cyclone DDS, LCM) and the private-namespace tests (iproute2, util-linux)
PKGS="$PKGS cyclonedds-dev cyclonedds-tools liblcm-dev liblcm-bin libglib2.0-dev iproute2 util-linux"
# Firmware cross build and the on-target test under QEMU
PKGS="$PKGS gcc-arm-none-eabi libnewlib-arm-none-eabi binutils-arm-none-eabi qemu-system-arm"

missing=""
for p in $PKGS; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing="$missing $p"
    fi
done

if [ -z "$missing" ]; then
    echo "install-deps: all packages present"
    exit 0
fi
if [ "${1:-}" = "--check" ]; then
    echo "install-deps: missing:$missing"
    exit 1
fi

echo "install-deps: installing Debian packages:$missing" >&2
SUDO=""
if [ "$(id -u)" != 0 ]; then
    SUDO=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q >&2
# shellcheck disable=SC2086
$SUDO apt-get install -y -q --no-install-recommends $missing >&2
echo "install-deps: done" >&2
