#!/bin/sh
# install-deps.sh: the one place that lists the Debian packages libarrest's build and tests need.
# Usage: scripts/install-deps.sh [--check]
#   --check  only report which packages are missing (exit 1 if any), install nothing.
# Runs apt-get through sudo when not root. Safe to run repeatedly: installed packages are skipped.
# Test dependencies that Debian does not package come from PyPI, pinned, into the project's own
# virtual environment $VENV (default build/venv, made with Debian's python3; nothing is installed
# into the system's or the user's Python). Tests run its python: build/venv/bin/python.
set -eu

# Build and unit tests
PKGS="build-essential pkg-config libcmocka-dev clang"
# The AVX-512 kernel's test on processors without AVX-512: SIMDe's portable AVX-512 operations
PKGS="$PKGS libsimde-dev"
# The AVX-512 paths on an emulated AVX-512 processor (scripts/avx512-emulated.sh): Bochs with its
# text display, the boot loader and image tools, busybox for the emulated machine's shell
PKGS="$PKGS bochs bochsbios vgabios bochs-term isolinux syslinux-common genisoimage busybox-static cpio"
# libFuzzer and the sanitizer runtimes for clang (fuzz targets)
PKGS="$PKGS libclang-rt-14-dev"
# Reference numerics for test vectors (python3-scipy) and plots (gnuplot-nox)
PKGS="$PKGS python3 python3-numpy python3-scipy gnuplot-nox"
# Middleware for publishing (Cyclone DDS, LCM) and the private-namespace tests (iproute2, util-linux)
PKGS="$PKGS cyclonedds-dev cyclonedds-tools liblcm-dev liblcm-bin libglib2.0-dev iproute2 util-linux"
# Firmware cross build and the on-target test under QEMU
PKGS="$PKGS gcc-arm-none-eabi libnewlib-arm-none-eabi binutils-arm-none-eabi qemu-system-arm"
# The project's Python environment for the PyPI test clients below; DDS Security's demo PKI
# (openssl)
PKGS="$PKGS python3-venv openssl"
# Fast DDS and its type generator (Java): the interoperability test with another DDS vendor
PKGS="$PKGS fastddsgen libfastrtps-dev"
# man pages of make install, generated from each tool's --help
PKGS="$PKGS help2man"

# PyPI packages of the test venv, pinned: the Cyclone DDS Python binding (an independent DDS
# implementation for the interoperability and ROS 2 type tests); the official MCAP reader (reads
# back the --mcap recordings)
VENV=${VENV:-build/venv}
PYPKGS="cyclonedds==11.0.1 mcap==1.6.0"

# install the pinned PyPI packages into $VENV unless they are there at these versions
venv_deps() {
    have=""
    if [ -x "$VENV/bin/python" ]; then
        have=$("$VENV/bin/python" -m pip freeze --disable-pip-version-check 2>/dev/null || true)
    fi
    lack=""
    for p in $PYPKGS; do
        printf '%s\n' "$have" | grep -qixF "$p" || lack="$lack $p"
    done
    [ -z "$lack" ] && return 0
    if [ "${1:-}" = "--check" ]; then
        echo "install-deps: missing in $VENV:$lack"
        return 1
    fi
    echo "install-deps: installing into $VENV:$lack" >&2
    [ -x "$VENV/bin/python" ] || /usr/bin/python3 -m venv "$VENV" >&2
    # shellcheck disable=SC2086
    "$VENV/bin/python" -m pip install -q --disable-pip-version-check $lack >&2
}

missing=""
for p in $PKGS; do
    if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
        missing="$missing $p"
    fi
done

if [ -z "$missing" ]; then
    venv_deps "${1:-}"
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
venv_deps
echo "install-deps: done" >&2
